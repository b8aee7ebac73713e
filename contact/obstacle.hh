// Rigid obstacles given by a signed distance function d (positive outside
// the obstacle, negative inside), the form DESIGN.md ("Gap and normal for
// rigid obstacles") uses for the small- and, later, large-deformation
// contact constraint d(x_p + u_p) >= 0, linearised as
// d(x_p) + ∇d(x_p)·u_p >= 0.
//
// Analytic obstacles (half-space, ball, cylinder) give exact distances and
// gradients; an obstacle given as a muParser expression gets its gradient by
// central differences (so the expression should be a true signed distance,
// or at least have |∇d| ≈ 1 near the body, for the gap to be a length).
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "contact/expression.hh"
#include "contact/rigid_motion.hh"
#include "grid/mesh.hh"

namespace cmg::contact {

class Obstacle {
 public:
  virtual ~Obstacle() = default;
  /// Signed distance: > 0 outside the obstacle (where the body may be).
  virtual double distance(const grid::Point& x) const = 0;
  /// ∇d at x (|∇d| = 1 for a true distance). Default: central differences.
  virtual grid::Point gradient(const grid::Point& x) const;
  /// ∇²d at x, row-major 3 × 3: the curvature of the obstacle's surface
  /// (for a distance, (I − nnᵀ)/r for a ball of radius r; 0 for a plane),
  /// which the Lagrangian of the large-deformation contact problem needs.
  /// Default: central differences of gradient().
  virtual std::array<double, 9> hessian(const grid::Point& x) const;
  /// One line for reports ("plane through (0,0,0) with normal (0,0,1)").
  virtual std::string describe() const = 0;
};

/// The half-space {(x − p)·n ≤ 0}: the body lives on the side n points to.
std::unique_ptr<Obstacle> make_plane_obstacle(const grid::Point& point, const grid::Point& normal);
/// A rigid ball |x − c| ≤ R (in 2D: a disc, z ignored if c and x have z = 0).
std::unique_ptr<Obstacle> make_sphere_obstacle(const grid::Point& centre, double radius);
/// A rigid infinite cylinder of radius R around the line through p along a.
std::unique_ptr<Obstacle> make_cylinder_obstacle(const grid::Point& point, const grid::Point& axis, double radius);
/// d given as an expression in x, y, z; `length_scale` sets the difference
/// step of the gradient (1e-6 × length_scale).
std::unique_ptr<Obstacle> make_expression_obstacle(const Expression& distance, double length_scale);

/// An obstacle by name, for parameter files and comparison loops:
/// "plane" (point, normal), "sphere" (centre, radius), "cylinder" (point,
/// axis, radius) or "distance" (an expression d(x, y, z), positive outside).
/// "stl" (file: a closed triangulated surface, surface_obstacle.hh),
/// "surface" (the same given as a gmsh .msh or .geo) or "level-set" (file:
/// a sampled distance, level_set_grid.hh). Any of them
/// is sampled on a Cartesian grid (level_set_grid.hh) when grid_cells has
/// a positive entry: trilinear interpolation instead of the exact distance,
/// for speed.
struct ObstacleSpec {
  std::string type;
  grid::Point point{}, normal{}, centre{}, axis{};
  double radius = 0.0;
  std::string distance;
  std::string file;
  grid::Point grid_lower{}, grid_upper{};
  std::array<int, 3> grid_cells{0, 0, 0};
};
/// Throws std::invalid_argument for an unknown type and whatever the
/// factories throw (a zero normal, a bad expression, ...).
std::unique_ptr<Obstacle> make_obstacle(const ObstacleSpec& spec);

}  // namespace cmg::contact
