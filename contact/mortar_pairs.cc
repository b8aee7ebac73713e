#include "contact/mortar_pairs.hh"

#include <fmt/format.h>

#include <stdexcept>

#include "transfer/basis_change.hh"

namespace cmg::contact {

void check_pair_options(const PairOptions& pair) {
  if (pair.slave == pair.master)
    throw std::runtime_error(fmt::format(
        "the slave and master surfaces are the same boundary '{}'; a pair couples two different surfaces", pair.slave));
  if (pair.mortar.basis == transfer::MultiplierBasis::standard && !pair.glued)
    throw std::runtime_error(
        "basis = \"standard\" is for glued pairs only (the weak non-penetration condition does not decouple into "
        "one box per node); use basis = \"dual\" for contact");
}

void check_pair_meets(const PairOptions& pair, double overlap_area, const std::string& when) {
  if (pair.glued || overlap_area > 0) return;
  throw std::runtime_error(fmt::format(
      "the surfaces '{}' and '{}' never come within the search distance {:g} of each other along the slave "
      "normals{}, so the pair would constrain nothing; check the surface names or raise the search distance "
      "above the gap",
      pair.slave, pair.master, pair.mortar.search_distance, when));
}

std::string missed_slave_nodes_message(long count, double depth, double face_size, long node, const grid::Point& x,
                                       double search_distance) {
  return fmt::format(
      "after the solve {} slave nodes that carry no constraint have passed through the master surface, by up to "
      "{:.4g} (slave face size {:.4g} there) at slave node {} ({:.6g}, {:.6g}, {:.6g}): the search distance {:.4g} "
      "is shorter than the approach there; raise search_distance",
      count, depth, face_size, node, x[0], x[1], x[2], search_distance);
}

void check_slave_nodes_free(const PairOptions& pair, const std::vector<int>& constrained_nodes,
                            const solver::DofMask& fixed, int d) {
  for (int p : constrained_nodes)
    for (int c = 0; c < d; ++c)
      if (fixed[static_cast<long>(d) * p + c])
        throw std::runtime_error(fmt::format(
            "slave node {} of '{}' has Dirichlet data: make the other side the slave, move the Dirichlet boundary "
            "or set crosspoints = \"remove\"",
            p, pair.slave));
}

std::vector<int> mortar_pair_order(const std::vector<PairNodes>& pairs, int n_nodes) {
  const int m = static_cast<int>(pairs.size());
  // The pair whose slave set holds each node.
  std::vector<int> slave_of(n_nodes, -1);
  for (int k = 0; k < m; ++k)
    for (int p : pairs[k].slave) {
      if (p < 0 || p >= n_nodes) throw std::out_of_range(fmt::format("mortar_pair_order: node {} out of range", p));
      if (slave_of[p] >= 0 && slave_of[p] != k)
        throw std::runtime_error(fmt::format("{} and {} share slave node {}: a node can carry one multiplier only",
                                             pairs[slave_of[p]].name, pairs[k].name, p));
      slave_of[p] = k;
    }
  // j before k whenever M_j ∩ S_k ≠ ∅.
  std::vector<std::vector<char>> before(m, std::vector<char>(m, 0));
  std::vector<std::vector<int>> witness(m, std::vector<int>(m, -1));
  for (int j = 0; j < m; ++j)
    for (int p : pairs[j].master) {
      if (p < 0 || p >= n_nodes) throw std::out_of_range(fmt::format("mortar_pair_order: node {} out of range", p));
      const int k = slave_of[p];
      if (k >= 0 && k != j && !before[j][k]) before[j][k] = 1, witness[j][k] = p;
    }
  std::vector<int> order;
  std::vector<char> placed(m, 0);
  while (static_cast<int>(order.size()) < m) {
    // The first unplaced pair in the given order that nothing unplaced must precede.
    int next = -1;
    for (int k = 0; k < m && next < 0; ++k) {
      if (placed[k]) continue;
      bool free = true;
      for (int j = 0; j < m && free; ++j) free = placed[j] || !before[j][k];
      if (free) next = k;
    }
    if (next < 0) {
      for (int j = 0; j < m; ++j)
        for (int k = 0; k < m; ++k)
          if (!placed[j] && !placed[k] && before[j][k])
            throw std::runtime_error(fmt::format(
                "the mortar pairs cannot be ordered: the master of {} carries slave node {} of {}, and the pairs "
                "form a cycle of such dependencies; choose the slave sides so that no surface is a master of one "
                "pair where it is the slave of another",
                pairs[j].name, witness[j][k], pairs[k].name));
    }
    placed[next] = 1;
    order.push_back(next);
  }
  return order;
}

// Contact pairs keep the change on the finest level only (their slave dofs
// are free unless active); glued slave dofs are never free, so a coarse
// function must satisfy the coarse tied condition, or it is cut at the fine
// slave dofs (the V-cycle rate then grows with the levels).
std::vector<std::string> add_coarse_glued_changes(const grid::GridHierarchy& hierarchy, int level,
                                                  const std::vector<PairOptions>& pairs, const std::vector<int>& order,
                                                  int block_size, std::vector<solver::Matrix>& prolongations) {
  std::vector<std::string> messages;
  const int d = block_size;
  for (int l = level - 1; l >= 0; --l) {
    const grid::Mesh& cmesh = hierarchy.level(l);
    std::vector<transfer::MortarBasisChange> changes;
    try {
      for (int k : order) {
        if (!pairs[k].glued) continue;
        transfer::MortarCoupling coupling(cmesh, {pairs[k].slave}, cmesh, {pairs[k].master}, pairs[k].mortar);
        if (coupling.overlap_area() <= 0) continue;
        changes.emplace_back(coupling, transfer::same_mesh_layout(coupling, cmesh.n_nodes(), d),
                             transfer::Interface::tied);
      }
    } catch (const std::exception& e) {
      messages.push_back(
          fmt::format("no mortar basis change on coarse level {} ({}); that level keeps the nodal basis", l, e.what()));
      changes.clear();
    }
    if (changes.empty()) continue;
    solver::Matrix& up = prolongations[l];  // level l -> l + 1
    for (const auto& ch : changes) up = ch.transform_prolongation_columns(up);
    std::vector<char> removed(up.cols(), 0);
    for (const auto& ch : changes)
      for (int p : ch.constrained_nodes())
        for (int c = 0; c < d; ++c) removed[d * p + c] = 1;
    up.prune([&](int, int col, double) { return !removed[col]; });
    up.makeCompressed();
    if (l > 0) {
      solver::Matrix& down = prolongations[l - 1];  // level l - 1 -> l
      for (const auto& ch : changes) down = ch.transform_prolongation(down);
    }
  }
  return messages;
}

}  // namespace cmg::contact
