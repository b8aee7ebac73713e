// What the MPI tests share: matching gathered nodes with a serial mesh's
// nodes by their coordinates (the distributed and the serial hierarchy
// number nodes differently, but refinement puts them at the same points).
#pragma once

#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <stdexcept>
#include <vector>

#include "grid/mesh.hh"

namespace cmg::parallel::test {

/// For each point of `gathered` the index of the serial node at the same
/// place (to 1e-9); throws if one has none.
inline std::vector<int> match_nodes(const std::vector<grid::Point>& gathered, const std::vector<grid::Point>& serial) {
  auto key = [](const grid::Point& p) {
    return std::array<long, 3>{std::lround(p[0] * 1e9), std::lround(p[1] * 1e9), std::lround(p[2] * 1e9)};
  };
  std::map<std::array<long, 3>, int> where;
  for (int i = 0; i < static_cast<int>(serial.size()); ++i) where.emplace(key(serial[i]), i);
  std::vector<int> out(gathered.size());
  for (std::size_t i = 0; i < gathered.size(); ++i) {
    auto it = where.find(key(gathered[i]));
    if (it == where.end()) throw std::runtime_error("match_nodes: a distributed node is no serial node");
    out[i] = it->second;
  }
  return out;
}

}  // namespace cmg::parallel::test
