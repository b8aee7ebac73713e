// The rigid motion of an obstacle along the load path of a large-deformation
// run (contact/large_deformation.hh): translation, a piecewise-linear path
// and rotation as functions of the load parameter t. Its own file, without
// the obstacles, so that the parameter reader can validate a path.
#pragma once

#include <array>
#include <vector>

#include "grid/mesh.hh"

namespace cmg::contact {

/// A rigid motion of an obstacle with the load parameter t ∈ [0, 1]: at t
/// the obstacle is rotated by t × angle about the axis through `centre`
/// and then translated by T(t) — t × translation, or, where a path is
/// given, the piecewise-linear interpolation of its knots (T(0) = 0), so
/// that indentation (a translation), pressing in and then sliding (a path)
/// and rolling (with a rotation) are expressible.
/// The moved obstacle's distance is d_t(y) = d(x) at the reference point
/// x = R(t)ᵀ(y − centre − T(t)) + centre, and ∇d_t(y) = R(t) ∇d(x).
struct RigidMotion {
  grid::Point translation{0, 0, 0};
  grid::Point axis{0, 0, 1};  ///< rotation axis (normalised by the motion; in 2D: z)
  double angle = 0.0;         ///< rotation angle at t = 1, radians
  grid::Point centre{0, 0, 0};
  /// Knots {t, Tx, Ty, Tz}, t increasing in (0, 1] and ending at 1; when
  /// not empty it replaces `translation` (check_path validates it).
  std::vector<std::array<double, 4>> path;
  /// Throws std::invalid_argument naming the knot that breaks the rules above.
  void check_path() const;
  /// T(t).
  grid::Point translation_at(double t) const;
  bool moves() const;
  /// x for the deformed point y at load t.
  grid::Point to_reference(const grid::Point& y, double t) const;
  /// y = R(t)(x − centre) + centre + T(t): where the obstacle's reference
  /// point x is at load t (the inverse of to_reference).
  grid::Point to_current(const grid::Point& x, double t) const;
  /// R(t) v: a direction of the reference obstacle in the moved one.
  grid::Point rotate(const grid::Point& v, double t) const;
};

}  // namespace cmg::contact
