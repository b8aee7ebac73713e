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
#include <utility>
#include <vector>

#include "contact/contact_boundary.hh"
#include "grid/grid_hierarchy.hh"
#include "solver/types.hh"
#include "transfer/mortar_coupling.hh"

namespace cmg::contact {

/// Two deformable bodies of the mesh coupled on non-matching surfaces.
struct PairOptions {
  PairOptions() = default;
  PairOptions(std::string slave_boundary, std::string master_boundary, bool glued_interface = false,
              transfer::MortarOptions mortar_options = {})
      : slave(std::move(slave_boundary)),
        master(std::move(master_boundary)),
        glued(glued_interface),
        mortar(mortar_options) {}
  std::string slave, master;  ///< boundary names
  bool glued = false;         ///< tied interface instead of contact
  transfer::MortarOptions mortar;
};

/// The rules a pair's options must keep (different surfaces; the dual
/// basis for contact); std::runtime_error saying which is broken.
void check_pair_options(const PairOptions& pair);

/// A contact pair whose surfaces do not overlap within the search distance
/// (`overlap_area` ≤ 0, MortarCoupling::overlap_area()) constrains nothing:
/// solving without it would let the bodies pass through each other
/// unnoticed. std::runtime_error naming the surfaces, `when` ("" or e.g.
/// " in the initial configuration") after "of each other".
void check_pair_meets(const PairOptions& pair, double overlap_area, const std::string& when = "");

/// Constrained slave nodes (system nodes) may not carry Dirichlet data
/// (`fixed`, per dof of block size d): std::runtime_error naming the node.
void check_slave_nodes_free(const PairOptions& pair, const std::vector<int>& constrained_nodes,
                            const solver::DofMask& fixed, int d);

/// After a solve, slave nodes missed by the search distance: the rule is
/// missed_by_search (contact/contact_boundary.hh), with the deformed
/// configuration's g̃_p/D_pp as the penetration and the slave face size.
/// The error text for `count` such nodes, the deepest at `node` (`x`).
std::string missed_slave_nodes_message(long count, double depth, double face_size, long node, const grid::Point& x,
                                       double search_distance);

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

/// Glued pairs on the coarse levels (transfer/basis_change.hh, "Coarse
/// levels"): the coupling and tied basis change T_l of every glued pair in
/// `order` on each level l < `level` of the hierarchy, each prolongation
/// P_l (level l−1 → l, prolongations[l − 1], blocks expanded to block_size)
/// turned into T_l⁻¹ P_l T_{l−1} without the columns of the coarse glued
/// slave dofs. The finest prolongation gets only its columns changed: its
/// rows are the caller's (T_L⁻¹ with all pairs of the finest level).
/// Returns a message per level where a coupling failed (that level keeps
/// the nodal basis).
std::vector<std::string> add_coarse_glued_changes(const grid::GridHierarchy& hierarchy, int level,
                                                  const std::vector<PairOptions>& pairs, const std::vector<int>& order,
                                                  int block_size, std::vector<solver::Matrix>& prolongations);

}  // namespace cmg::contact
