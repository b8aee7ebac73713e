// The composition order of several mortar basis changes
// (contact/mortar_pairs.hh): a pair whose master carries another pair's
// slave nodes goes first; shared slave nodes and cycles are errors.
#include <gtest/gtest.h>

#include <stdexcept>

#include "contact/mortar_pairs.hh"

using cmg::contact::mortar_pair_order;
using cmg::contact::PairNodes;

TEST(MortarPairOrder, IndependentPairsKeepTheirOrder) {
  const std::vector<PairNodes> p = {{{0, 1}, {2, 3}, "a"}, {{4, 5}, {6, 7}, "b"}, {{8}, {9}, "c"}};
  EXPECT_EQ(mortar_pair_order(p, 10), (std::vector<int>{0, 1, 2}));
}

TEST(MortarPairOrder, MasterCarryingAnotherSlaveGoesFirst) {
  // Pair 0's slave {0, 1} shares node 1 with pair 2's master: 2 before 0.
  // Pair 1's master holds pair 2's slave node 4: 1 before 2.
  const std::vector<PairNodes> p = {{{0, 1}, {2, 3}, "a"}, {{5}, {4, 6}, "b"}, {{4}, {1, 7}, "c"}};
  const std::vector<int> order = mortar_pair_order(p, 8);
  EXPECT_EQ(order, (std::vector<int>{1, 2, 0}));
  // The rule: for j after k, master(j) ∩ slave(k) = ∅.
  for (std::size_t a = 0; a < order.size(); ++a)
    for (std::size_t b = a + 1; b < order.size(); ++b)
      for (int m : p[order[b]].master)
        for (int s : p[order[a]].slave) EXPECT_NE(m, s);
}

TEST(MortarPairOrder, SharedSlaveNodeAndCycleAreErrors) {
  const std::vector<PairNodes> shared = {{{0, 1}, {2}, "a"}, {{1, 3}, {4}, "b"}};
  try {
    mortar_pair_order(shared, 5);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("a and b share slave node 1"), std::string::npos) << e.what();
  }
  const std::vector<PairNodes> cycle = {{{0}, {1}, "a"}, {{1}, {0}, "b"}};
  try {
    mortar_pair_order(cycle, 2);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("cannot be ordered"), std::string::npos) << e.what();
  }
}
