// A contact surface: the tagged boundary facets of a mesh as a surface mesh
// of its own (line2 faces in 2D, tri3 or quad4 faces in 3D), with every face
// oriented so that its right-hand-rule normal points out of the body, and
// the nodal quantities the mortar coupling needs on it: the averaged
// (continuous) nodal normal field, the nodal areas ∫N_p dΓ and the nodes on
// the boundary of the surface.
//
// A Surface is a plain value: the mortar coupling only reads it. Its
// coordinates `x` may be overwritten (e.g. with the deformed configuration
// x + u) before a coupling is built; faces and numbering stay.
//
// Orientation convention (as grid/topology.hh): line2 (a, b) has the outer
// normal (b−a) rotated clockwise, (dy, −dx); tri3 (0,1,2) has
// (x1−x0)×(x2−x0); quad4 (gmsh order, counterclockwise) ∂x/∂ξ₁×∂x/∂ξ₂.
// make_surface decides "outward" per facet from the centroid of the cell the
// facet bounds, so meshes whose facets gmsh oriented either way are fine.
#pragma once

#include <string>
#include <vector>

#include "grid/mesh.hh"

namespace cmg::transfer {

struct Surface {
  int dim = 0;  ///< spatial dimension 2 or 3 (faces have dimension dim − 1)
  grid::FacetType face_type = grid::FacetType::line2;
  std::vector<int> mesh_node;   ///< surface node -> mesh node (sorted ascending)
  std::vector<grid::Point> x;   ///< coordinates per surface node
  std::vector<int> faces;       ///< n_faces * nodes_per_face surface node indices, outward
  std::vector<int> mesh_facet;  ///< face -> facet index in the mesh (-1 if built by hand)
  std::string source;           ///< for messages: mesh source and boundary names

  int nodes_per_face() const { return grid::nodes_per_facet(face_type); }
  int n_nodes() const { return static_cast<int>(x.size()); }
  int n_faces() const { return static_cast<int>(faces.size()) / nodes_per_face(); }
  int face_node(int f, int k) const { return faces[f * nodes_per_face() + k]; }
};

/// The facets of `mesh` whose tag has one of the physical `boundary_names`.
/// Throws std::runtime_error naming the mesh source and the name if the
/// mesh lacks a name (saying so if it is a volume, curve or point group
/// instead: the wrong dimension), if no facet carries the tags, if a facet
/// is no face of any cell or bounds two cells (an interior facet), or if
/// the facets are no consistently oriented surface: an edge (2D: a node)
/// shared by more than two facets or by two that run along it the same way
/// once oriented outward — the two sides of a fold, e.g. two bodies
/// touching along an edge. Those name the facets (mesh node ids, centre).
Surface make_surface(const grid::Mesh& mesh, const std::vector<std::string>& boundary_names);

/// The same by boundary tags (gmsh physical tags), with the same checks.
Surface make_surface_by_tags(const grid::Mesh& mesh, const std::vector<int>& tags);

/// Checks the arrays of a (hand-built) surface: sizes, node indices, dim
/// matching face type. Throws std::invalid_argument naming the defect.
void validate_surface(const Surface& s);

/// ∫N_p dΓ per surface node (exact for flat faces; Gauss order 2 on quads).
std::vector<double> node_areas(const Surface& s);
/// The contributions of face f: out[k] = ∫_f N_k dΓ, k < nodes_per_face.
void face_node_areas(const Surface& s, int f, double* out);

/// Averaged nodal normals: n_p = Σ_faces ∫_face N_p n̂ dΓ, normalised, where
/// n̂ is the face's unit outer normal (for warped quads varying over the
/// face). Interpolated with the face shape functions this is the continuous
/// slave normal field of the mortar projection (Popp et al., IJNME 83, 2010).
std::vector<grid::Point> averaged_normals(const Surface& s);

/// 1 for nodes on the boundary of the surface: in 2D nodes of exactly one
/// face, in 3D nodes of an edge that belongs to exactly one face.
std::vector<char> boundary_nodes(const Surface& s);

/// Area (length in 2D) of face f, by Gauss quadrature exact for flat faces.
double face_area(const Surface& s, int f);

/// The longest edge of face f (in 2D its length): the mesh size h of the
/// face for step and search bounds.
double longest_edge(const Surface& s, int f);
/// Per surface node the longest edge of its faces (the mesh size at a node).
std::vector<double> node_face_sizes(const Surface& s);

}  // namespace cmg::transfer
