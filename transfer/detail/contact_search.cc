#include "transfer/detail/contact_search.hh"

#include <CGAL/box_intersection_d.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace cmg::transfer {

namespace {

using Box = CGAL::Box_intersection_d::Box_with_info_d<double, 3, int>;

std::vector<Box> face_boxes(const Surface& s, double grow, const std::vector<grid::Point>* normals) {
  std::vector<Box> boxes;
  boxes.reserve(s.n_faces());
  const int npf = s.nodes_per_face();
  for (int f = 0; f < s.n_faces(); ++f) {
    double lo[3], hi[3];
    for (int j = 0; j < 3; ++j) lo[j] = hi[j] = s.x[s.face_node(f, 0)][j];
    auto include = [&](const grid::Point& p, double t, const grid::Point& n) {
      for (int j = 0; j < 3; ++j) {
        lo[j] = std::min(lo[j], p[j] + t * n[j]);
        hi[j] = std::max(hi[j], p[j] + t * n[j]);
      }
    };
    const grid::Point zero{0, 0, 0};
    for (int k = 0; k < npf; ++k) include(s.x[s.face_node(f, k)], 0.0, zero);
    double size = 0;
    for (int j = 0; j < 3; ++j) size = std::max(size, hi[j] - lo[j]);
    double iso = grow;
    if (normals && grow > 0) {
      // ē: the mean normal; c bounds |Σ N_i n_i| from below.
      grid::Point e{0, 0, 0};
      for (int k = 0; k < npf; ++k)
        for (int j = 0; j < 3; ++j) e[j] += (*normals)[s.face_node(f, k)][j];
      const double len = std::hypot(e[0], e[1], e[2]);
      double c = len > 0 ? 1.0 : 0.0;
      for (int k = 0; k < npf && len > 0; ++k) {
        const auto& n = (*normals)[s.face_node(f, k)];
        c = std::min(c, (n[0] * e[0] + n[1] * e[1] + n[2] * e[2]) / len);
      }
      if (c >= 0.2) {
        for (int k = 0; k < npf; ++k) {
          const auto& x = s.x[s.face_node(f, k)];
          const auto& n = (*normals)[s.face_node(f, k)];
          include(x, grow / c, n);
          include(x, -grow / c, n);
        }
        iso = 0.0;
      }
    }
    const double g = iso + 1e-10 * size;
    for (int j = 0; j < 3; ++j) lo[j] -= g, hi[j] += g;
    boxes.emplace_back(lo, hi, f);
  }
  return boxes;
}

}  // namespace

std::vector<std::array<int, 2>> candidate_pairs(const Surface& slave, const Surface& master, double search_distance,
                                                const std::vector<grid::Point>* slave_normals) {
  if (!(search_distance >= 0)) throw std::invalid_argument("candidate_pairs: search distance < 0");
  if (slave_normals && static_cast<int>(slave_normals->size()) != slave.n_nodes())
    throw std::invalid_argument("candidate_pairs: one normal per slave node expected");
  std::vector<Box> a = face_boxes(slave, search_distance, slave_normals), b = face_boxes(master, 0.0, nullptr);
  std::vector<std::array<int, 2>> pairs;
  pairs.reserve(4 * (a.size() + b.size()));
  // box_intersection_d reorders both ranges; the infos keep the face ids.
  CGAL::box_intersection_d(a.begin(), a.end(), b.begin(), b.end(), [&](const Box& s, const Box& m) {
    pairs.push_back({s.info(), m.info()});
  });
  std::sort(pairs.begin(), pairs.end());
  return pairs;
}

}  // namespace cmg::transfer
