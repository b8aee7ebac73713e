// Contact search: the candidate pairs (slave face, master face) whose
// axis-aligned bounding boxes intersect once the slave boxes are enlarged by
// a search distance, found with CGAL's box_intersection_d (Zomorodian &
// Edelsbrunner, "Fast software for box intersections", IJCGA 12, 2002):
// O(n log^d n + k) for n boxes and k reported pairs, i.e. close to linear
// in the surface size for the k = O(n) pairs of a contact interface.
//
// The search is purely geometric and conservative: pairs may not overlap
// after projection; the segment integration discards those.
#pragma once

#include <array>
#include <vector>

#include "transfer/surface.hh"

namespace cmg::transfer {

/// Pairs {slave face, master face}, sorted by slave face, then master face.
/// Without `slave_normals`, slave boxes grow by `search_distance` (≥ 0) in
/// every direction. With the nodal normals n_i of the slave surface, a slave
/// box is that of the prism its face sweeps along the normal field out to
/// ±search_distance (the points X_i ± δ n_i, with δ enlarged for the
/// normalisation of the interpolated field: |Σ N_i n_i| ≥ min_i n_i·ē): all
/// master points within that normal distance, and only a thin layer beside
/// it — on a large search distance the isotropic box found ~150 candidates
/// per overlapping pair. Faces whose normals spread too much (min_i n_i·ē <
/// 0.2) keep the isotropic box. All boxes also grow by a relative 1e-10 of
/// their size, so touching faces are found.
std::vector<std::array<int, 2>> candidate_pairs(const Surface& slave, const Surface& master, double search_distance,
                                                const std::vector<grid::Point>* slave_normals = nullptr);

}  // namespace cmg::transfer
