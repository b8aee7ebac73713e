// Geometry of one surface face (line2 in 2D, tri3 or quad4 in 3D) for the
// mortar integration: evaluation of the isoparametric map and its tangents,
// the interpolated nodal normal field, and the two projections the segment
// integration needs, both solved by Newton's method:
//
//  * ray intersection: the point x_f(ξ) of the face on the line o + t·d
//    (the plane → slave face map along the auxiliary-plane normal, and the
//    slave → master map along the slave normal at a quadrature point);
//  * normal-field projection: the point x_f(ξ) whose interpolated normal
//    n_h(ξ) = Σ N_j(ξ) n_j passes through a given point p,
//    x_f(ξ) + t·n_h(ξ) = p (master vertices onto the slave face; Yang,
//    Laursen & Meng, IJNME 62, 2005; Popp et al., IJNME 83, 2010).
//
// The maps are extrapolated outside the reference element, so projections
// of points beyond the face are defined (and needed to clip). Reference
// conventions are grid/reference_element.hh's (gmsh's): line2 on [−1,1],
// tri3 on the unit simplex, quad4 on [−1,1]²; in 2D only x, y enter and the
// second reference coordinate is unused (0).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products
#include <array>

#include "grid/reference_element.hh"
#include "transfer/surface.hh"

namespace cmg::transfer {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

/// Shape function values N[k] and reference gradients dN[k] (∂/∂ξ₁, ∂/∂ξ₂)
/// of line2 / tri3 / quad4 at ξ (inline: hot loop of the integration).
void face_shape(grid::Shape s, const Vec2& xi, double* N, Vec2* dN = nullptr);

struct FaceGeometry {
  grid::Shape shape = grid::Shape::line2;
  int dim = 2;             ///< spatial dimension
  int n = 2;               ///< nodes
  std::array<Vec3, 4> X;   ///< node coordinates
  std::array<Vec3, 4> nn;  ///< nodal normals (only for the normal-field projection)
  double h = 1.0;          ///< size(), cached by of()

  /// Face f of s; nodal normals from `normals` if given (surface node indexed).
  static FaceGeometry of(const Surface& s, int f, const std::vector<grid::Point>* normals = nullptr);

  /// x(ξ); tangents t1 = ∂x/∂ξ₁, t2 = ∂x/∂ξ₂ (t2 = 0 in 2D); N the shape values.
  void eval(const Vec2& xi, double* N, Vec3& x, Vec3& t1, Vec3& t2) const;
  Vec3 point(const Vec2& xi) const;
  /// Unnormalised geometric normal: (t1.y, −t1.x, 0) in 2D, t1 × t2 in 3D;
  /// its length is the area element dΓ/dξ.
  Vec3 normal(const Vec2& xi) const;
  /// n_h(ξ) = Σ N_j(ξ) n_j (not normalised).
  Vec3 field_normal(const Vec2& xi) const;
  /// Reference centroid: 0 (line2), (1/3, 1/3) (tri3), (0, 0) (quad4).
  Vec2 centre() const;
  /// Mean distance of the nodes from their centroid (a length scale).
  double size() const;
  void update_size() { h = size() > 0 ? size() : 1.0; }
};

struct FaceProjection {
  Vec2 xi = Vec2::Zero();
  double t = 0.0;  ///< the line parameter (a signed distance if |d| = 1)
  bool converged = false;
};

/// Solve x_f(ξ) = o + t·d (Newton from the centre; exact in one step for
/// line2/tri3). Not converged if d is (nearly) tangent to the face or Newton
/// stalls.
FaceProjection intersect_ray(const FaceGeometry& f, const Vec3& o, const Vec3& d);

/// Solve x_f(ξ) + t·n_h(ξ) = p with f's nodal normals (Newton from the
/// centre).
FaceProjection project_along_normal_field(const FaceGeometry& f, const Vec3& p);

}  // namespace cmg::transfer
