// A rigid obstacle given by its signed distance sampled on a Cartesian grid
// (a level set), for large-deformation contact with obstacles whose exact
// distance is expensive (a large triangulated surface, an expression) or
// only available as samples (from a file). Trilinear interpolation of the
// node values (bilinear in 2D) — the standard level-set representation of
// rigid bodies in contact, e.g. Osher & Fedkiw, "Level Set Methods and
// Dynamic Implicit Surfaces" (Springer 2003), ch. 1–2.
//
// The gradient is the exact derivative of the trilinear interpolant in the
// cell holding x, so distance and gradient are consistent (a Newton or
// TNNMG linearisation sees the function it is evaluated against) and a
// plane is reproduced exactly; the gradient jumps across cell faces and
// |∇d| is not exactly 1. The interpolation error of a smooth distance is
// O(h²); near edges and corners of the obstacle (kinks of d) it is O(h).
//
// File format (ASCII, written by write(), read by read()):
//   contactmg-level-set 1
//   lower x y z
//   upper x y z
//   cells nx ny nz
//   then (nx+1)(ny+1)(nz+1) values, whitespace separated (write() puts one
//   x-row per line), x index fastest, then y, then z.
// nx, ny >= 1; nz = 0 is a 2D grid: z is ignored (upper z must equal lower
// z). Values are written in the shortest form that reads back bit-identical.
#pragma once

#include <array>
#include <string>
#include <vector>

#include "contact/obstacle.hh"
#include "grid/mesh.hh"

namespace cmg::contact {

/// The signed distance of a source obstacle sampled on the nodes of a
/// Cartesian grid over the box [lower, upper] with `cells` cells per
/// direction. Owns its values; immutable after construction, so concurrent
/// queries are safe.
///
/// Outside the box: d(x) = |x − x̂| + d_h(x̂) with x̂ the point of the box
/// closest to x (x clamped to the box) and d_h the interpolant, and ∇d the
/// exact gradient of that expression. For a true signed distance the triangle
/// inequality makes this an upper bound of the distance, exact when the
/// closest obstacle point lies straight below x̂ along the box normal; it can
/// overestimate the gap (the unsafe side for contact) elsewhere, so the box
/// should contain every position a body point can reach.
class LevelSetGridObstacle final : public Obstacle {
 public:
  /// Samples source.distance at the grid nodes (sequential: source need not
  /// be thread-safe). Throws std::invalid_argument unless lower < upper in x
  /// and y and, for nz >= 1, in z (for nz = 0: lower z == upper z), nx, ny >= 1,
  /// nz >= 0, and for a non-finite sample (naming the node).
  LevelSetGridObstacle(const Obstacle& source, const grid::Point& lower, const grid::Point& upper,
                       const std::array<int, 3>& cells);

  /// Reads the format above; throws std::runtime_error "path:line: ..." for a
  /// missing file, a wrong header, malformed or non-finite numbers, upper <=
  /// lower, bad cell counts and a wrong number of values.
  static LevelSetGridObstacle read(const std::string& path);
  /// Writes the format above; throws std::runtime_error naming the file.
  void write(const std::string& path) const;

  double distance(const grid::Point& x) const override;
  /// Exact gradient of the interpolant (of the extension outside the box).
  grid::Point gradient(const grid::Point& x) const override;
  std::string describe() const override;

  const grid::Point& lower() const { return lower_; }
  const grid::Point& upper() const { return upper_; }
  const std::array<int, 3>& cells() const { return cells_; }
  /// The node values, x index fastest.
  const std::vector<double>& values() const { return values_; }

 private:
  LevelSetGridObstacle(const grid::Point& lower, const grid::Point& upper, const std::array<int, 3>& cells,
                       std::vector<double> values, std::string origin);
  void evaluate(const grid::Point& x, double* value, grid::Point* gradient) const;

  grid::Point lower_, upper_, h_;
  std::array<int, 3> cells_;
  std::vector<double> values_;
  std::string origin_;  // what the values came from, for describe()
};

}  // namespace cmg::contact
