// The contact boundary of a body: the nodes of the facets with the given
// boundary names, each with its boundary area ∫φ_p dΓ (the weight that turns
// a nodal contact force into a pressure) and its averaged outer normal
// (area-weighted mean of the outer normals of the facets around it).
#pragma once

#include <string>
#include <vector>

#include "grid/mesh.hh"

namespace cmg::contact {

struct BoundaryNodes {
  std::vector<int> nodes;                 ///< sorted, unique
  std::vector<double> area;               ///< ∫φ_p dΓ per node
  std::vector<grid::Point> outer_normal;  ///< unit, per node
};

/// Throws std::runtime_error naming a boundary name the mesh lacks.
BoundaryNodes boundary_nodes(const grid::Mesh& mesh, const std::vector<std::string>& names);

/// After a solve, a node of a contact surface that carried no constraint
/// (beyond the search distance) and now lies `penetration` inside the other
/// side (a mortar pair's master: the deformed g̃_p/D_pp, negated; a rigid
/// obstacle: its distance) was missed by the search distance, not resolved,
/// when that is more than a hundredth of its face size (what the linearised
/// constraint lets touching nodes penetrate is second order in the slip
/// over the curvature, and at constrained nodes) plus round-off of the
/// geometry's extent. The check of contactmg run and contactmg-mpi alike.
inline bool missed_by_search(double penetration, double face_size, double extent) {
  return penetration > 1e-2 * face_size + 1e-9 * extent;
}

}  // namespace cmg::contact
