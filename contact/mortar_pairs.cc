#include "contact/mortar_pairs.hh"

#include <fmt/format.h>

#include <stdexcept>

namespace cmg::contact {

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

}  // namespace cmg::contact
