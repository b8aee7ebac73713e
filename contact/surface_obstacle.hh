// A rigid obstacle given by a closed triangulated surface (an STL file from
// CAD, a scanned die, an icosphere), for large-deformation contact where the
// gap d(x_p + u_p) and its gradient are evaluated at deformed positions far
// from where a small-deformation linearisation would stay valid.
//
// The signed distance is computed as in Bærentzen & Aanæs, "Signed distance
// computation using the angle weighted pseudonormal", IEEE TVCG 11 (2005)
// 243–253: one closest-point query in an AABB tree gives the closest point c
// and its facet; c is classified as lying in the facet interior, on an edge
// or at a vertex, and the sign is that of (x − c)·n for the facet normal, the
// edge pseudonormal (sum of the two facet normals) or the vertex's
// angle-weighted pseudonormal. For a closed, consistently oriented surface
// this sign is exact (Theorem 1 of the paper), also where the naive facet
// normal of an arbitrarily chosen closest facet fails (points above edges and
// vertices). A point-in-polyhedron test (CGAL::Side_of_triangle_mesh: ray
// shooting) would need a second tree query for the sign; here the one query
// gives both the magnitude and the sign, and also the gradient.
//
// CGAL is a private dependency: no CGAL header is included here.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "contact/obstacle.hh"
#include "grid/mesh.hh"

namespace cmg::contact {

/// A triangle soup with shared vertices. Facet numbers in messages are
/// 1-based (facet 1 is triangles[0]), as in the order of the file.
struct TriangulatedSurface {
  std::vector<grid::Point> points;
  std::vector<std::array<int, 3>> triangles;  ///< indices into points
  std::string source;                         ///< file name, for messages
};

/// Reads an ASCII or binary STL file with CGAL's STL reader (exactly equal
/// vertices are merged). Binary files are recognised by their size
/// (84 + 50 N bytes for N facets), ASCII files by "solid" and must be 7-bit
/// text; the normals in the file are ignored (orientation comes from the
/// vertex order). Throws std::runtime_error naming the file for a missing or unreadable
/// file, a file that is not an STL, zero facets, non-finite coordinates and a
/// degenerate (zero-area) facet (naming its number and vertices). Does not
/// check closedness: see validate_closed_surface.
TriangulatedSurface read_stl(const std::string& path);

/// Reads the triangles of a gmsh surface mesh (.msh, or a .geo gmsh meshes:
/// grid::read_surface_triangles), for a closed surface given as a mesh
/// rather than as an STL file; facet numbers in messages are 1-based in
/// the order gmsh lists the triangles. Throws std::runtime_error naming the
/// file (what grid::read_surface_triangles refuses, non-finite coordinates).
/// Does not check closedness: see validate_closed_surface.
TriangulatedSurface read_surface_mesh(const std::string& path);

/// Checks that `surface` bounds a solid: every vertex index valid, every
/// coordinate finite, no zero-area facet, every edge shared by exactly two
/// facets which traverse it in opposite directions, the facets around each
/// vertex forming a single fan, non-zero enclosed volume, no two facets
/// intersecting other than in their shared vertices or edge, and the
/// components nested so that together they bound a volume. Either global
/// orientation is accepted (see enclosed_volume). Throws std::runtime_error
/// naming surface.source and the first offending edge (its vertex
/// coordinates), vertex or facet(s).
void validate_closed_surface(const TriangulatedSurface& surface);

/// The signed enclosed volume Σ p0·(p1 × p2)/6: positive for outward-oriented
/// facets (counter-clockwise seen from outside).
double enclosed_volume(const TriangulatedSurface& surface);

/// What one closest-point query gives.
struct SurfaceQuery {
  double distance = 0;     ///< signed: > 0 outside the surface
  grid::Point gradient{};  ///< unit; see TriangulatedSurfaceObstacle::gradient
  grid::Point closest{};   ///< the closest point on the surface
  int facet = -1;          ///< 0-based index of the facet holding it
};

/// The solid inside a closed surface as an obstacle: distance(x) > 0 outside
/// the surface (where the body may be), < 0 inside. Owns a copy of the
/// surface (oriented outward) and its AABB tree; all queries are const and
/// thread-safe (the tree and its distance-acceleration structure are built
/// in the constructor). Cost: O(log n) per query, O(n log n) to construct
/// (validation including the self-intersection test, tree, pseudonormals).
///
/// Limitations: the distance is to the polyhedron, not to the surface it
/// approximates (an icosphere of radius R is inside the ball, by at most the
/// sagitta of its facets); non-finite query points give NaN; a moved-from
/// obstacle may only be destroyed or assigned to.
class TriangulatedSurfaceObstacle final : public Obstacle {
 public:
  /// Validates (validate_closed_surface) and, if the enclosed volume is
  /// negative, reverses every facet, so an inward-oriented file is fine.
  explicit TriangulatedSurfaceObstacle(TriangulatedSurface surface);
  ~TriangulatedSurfaceObstacle() override;
  TriangulatedSurfaceObstacle(TriangulatedSurfaceObstacle&&) noexcept;
  TriangulatedSurfaceObstacle& operator=(TriangulatedSurfaceObstacle&&) noexcept;

  /// Exact signed distance to the polyhedron (up to rounding).
  double distance(const grid::Point& x) const override;
  /// sign·(x − c)/|x − c| for the closest point c: the gradient of the signed
  /// distance off the surface, a generalised gradient on the medial axis.
  /// For x on the surface (|x − c| < 1e-10 × bounding-box diagonal): the unit
  /// pseudonormal of the feature holding c.
  grid::Point gradient(const grid::Point& x) const override;
  /// 0: the facets are flat, and the edges and vertices are kinks, not
  /// curvature (a node resting on one has its reaction in the normal cone).
  std::array<double, 9> hessian(const grid::Point&) const override { return {}; }
  /// Distance, gradient and closest point from a single tree query.
  SurfaceQuery query(const grid::Point& x) const;
  /// "triangulated surface <file> (N facets)".
  std::string describe() const override;
  /// The surface as used: outward oriented.
  const TriangulatedSurface& surface() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// read_stl + TriangulatedSurfaceObstacle.
std::unique_ptr<Obstacle> make_stl_obstacle(const std::string& path);
/// read_surface_mesh + TriangulatedSurfaceObstacle.
std::unique_ptr<Obstacle> make_surface_mesh_obstacle(const std::string& path);

}  // namespace cmg::contact
