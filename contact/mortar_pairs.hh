// The order in which the mortar basis changes of several contact / glued
// pairs are composed (DESIGN.md, "The discrete problem").
//
// Each pair k changes the rows of its slave nodes S_k: x = T_1 T_2 ⋯ T_m x̃
// with T_k = I + E_k, E_k coupling S_k to its master nodes M_k. Pair k's
// weak condition is a bound on x̃_{S_k} only if the master values it sees
// are untouched by the changes applied after it in the product — i.e. a
// pair j placed after k must not have M_j ∩ S_k ≠ ∅ (T_k would have
// rewritten those master values). So a pair whose master carries another
// pair's slave nodes goes first; a cycle of such pairs has no valid order.
// The slave sets must be disjoint (one multiplier per slave node).
#pragma once

#include <string>
#include <vector>

namespace cmg::contact {

/// Node sets (system node numbers) of one pair's slave and master surfaces.
struct PairNodes {
  std::vector<int> slave, master;
  std::string name;  ///< for messages, e.g. "contact.pair[1] (b2_top / b3_bottom)"
};

/// An order of the pairs (indices into `pairs`) satisfying the rule above,
/// as close to the given order as possible (a stable topological sort).
/// Throws std::runtime_error naming the pairs and a shared node if two slave
/// sets intersect, or if the rule cannot be met (a cycle).
std::vector<int> mortar_pair_order(const std::vector<PairNodes>& pairs, int n_nodes);

}  // namespace cmg::contact
