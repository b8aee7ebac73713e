#include "contact/obstacle.hh"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

#include "contact/level_set_grid.hh"
#include "contact/surface_obstacle.hh"

namespace cmg::contact {
namespace {

using grid::Point;

Point sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
double dot(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Point scaled(const Point& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
Point normalized(const Point& a, const char* what) {
  const double n = std::sqrt(dot(a, a));
  if (!(n > 0)) throw std::runtime_error(fmt::format("obstacle: the {} must be a non-zero vector", what));
  return scaled(a, 1.0 / n);
}
std::string str(const Point& p) { return fmt::format("({:g}, {:g}, {:g})", p[0], p[1], p[2]); }

/// ∇²|v| = (I − v̂v̂ᵀ)/|v| for the offset v of x from a centre (a ball), or
/// from an axis along a (a cylinder: the axis direction removed too).
std::array<double, 9> curvature(const Point& v, const Point* axis) {
  const double r = std::sqrt(dot(v, v));
  std::array<double, 9> h{};
  if (!(r > 0)) return h;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      double e = (i == j ? 1.0 : 0.0) - v[i] * v[j] / (r * r);
      if (axis) e -= (*axis)[i] * (*axis)[j];
      h[3 * i + j] = e / r;
    }
  return h;
}

class PlaneObstacle final : public Obstacle {
 public:
  PlaneObstacle(const Point& p, const Point& n) : p_(p), n_(normalized(n, "plane normal")) {}
  double distance(const Point& x) const override { return dot(sub(x, p_), n_); }
  Point gradient(const Point&) const override { return n_; }
  std::array<double, 9> hessian(const Point&) const override { return {}; }
  std::string describe() const override { return fmt::format("plane through {} with normal {}", str(p_), str(n_)); }

 private:
  Point p_, n_;
};

class SphereObstacle final : public Obstacle {
 public:
  SphereObstacle(const Point& c, double r) : c_(c), r_(r) {
    if (!(r > 0)) throw std::runtime_error(fmt::format("obstacle: sphere radius must be positive, got {}", r));
  }
  double distance(const Point& x) const override { return std::sqrt(dot(sub(x, c_), sub(x, c_))) - r_; }
  Point gradient(const Point& x) const override {
    const Point v = sub(x, c_);
    const double n = std::sqrt(dot(v, v));
    return n > 0 ? scaled(v, 1.0 / n) : Point{0, 0, 1};
  }
  std::array<double, 9> hessian(const Point& x) const override { return curvature(sub(x, c_), nullptr); }
  std::string describe() const override { return fmt::format("sphere with centre {} and radius {:g}", str(c_), r_); }

 private:
  Point c_;
  double r_;
};

class CylinderObstacle final : public Obstacle {
 public:
  CylinderObstacle(const Point& p, const Point& a, double r) : p_(p), a_(normalized(a, "cylinder axis")), r_(r) {
    if (!(r > 0)) throw std::runtime_error(fmt::format("obstacle: cylinder radius must be positive, got {}", r));
  }
  Point radial(const Point& x) const {
    const Point v = sub(x, p_);
    return sub(v, scaled(a_, dot(v, a_)));
  }
  double distance(const Point& x) const override {
    const Point v = radial(x);
    return std::sqrt(dot(v, v)) - r_;
  }
  Point gradient(const Point& x) const override {
    const Point v = radial(x);
    const double n = std::sqrt(dot(v, v));
    return n > 0 ? scaled(v, 1.0 / n) : Point{0, 0, 1};
  }
  std::array<double, 9> hessian(const Point& x) const override { return curvature(radial(x), &a_); }
  std::string describe() const override {
    return fmt::format("cylinder through {} along {} with radius {:g}", str(p_), str(a_), r_);
  }

 private:
  Point p_, a_;
  double r_;
};

class ExpressionObstacle final : public Obstacle {
 public:
  ExpressionObstacle(const Expression& d, double scale) : d_(d), h_(1e-6 * (scale > 0 ? scale : 1.0)) {}
  double distance(const Point& x) const override { return d_(x[0], x[1], x[2]); }
  Point gradient(const Point& x) const override {
    Point g;
    for (int k = 0; k < 3; ++k) {
      Point a = x, b = x;
      a[k] += h_;
      b[k] -= h_;
      g[k] = (d_(a[0], a[1], a[2]) - d_(b[0], b[1], b[2])) / (2 * h_);
    }
    return g;
  }
  std::string describe() const override { return fmt::format("signed distance '{}'", d_.text()); }

 private:
  Expression d_;
  double h_;
};

}  // namespace

Point Obstacle::gradient(const Point& x) const {
  const double h = 1e-7;
  Point g;
  for (int k = 0; k < 3; ++k) {
    Point a = x, b = x;
    a[k] += h;
    b[k] -= h;
    g[k] = (distance(a) - distance(b)) / (2 * h);
  }
  return g;
}

std::array<double, 9> Obstacle::hessian(const Point& x) const {
  // Differences of the gradient: its own (default) differences use 1e-7,
  // so a wider step keeps their rounding out of the second derivative.
  const double h = 1e-5;
  std::array<double, 9> H;
  for (int k = 0; k < 3; ++k) {
    Point a = x, b = x;
    a[k] += h;
    b[k] -= h;
    const Point ga = gradient(a), gb = gradient(b);
    for (int i = 0; i < 3; ++i) H[3 * i + k] = (ga[i] - gb[i]) / (2 * h);
  }
  for (int i = 0; i < 3; ++i)  // symmetrised
    for (int j = i + 1; j < 3; ++j) H[3 * i + j] = H[3 * j + i] = 0.5 * (H[3 * i + j] + H[3 * j + i]);
  return H;
}

std::unique_ptr<Obstacle> make_plane_obstacle(const Point& point, const Point& normal) {
  return std::make_unique<PlaneObstacle>(point, normal);
}
std::unique_ptr<Obstacle> make_sphere_obstacle(const Point& centre, double radius) {
  return std::make_unique<SphereObstacle>(centre, radius);
}
std::unique_ptr<Obstacle> make_cylinder_obstacle(const Point& point, const Point& axis, double radius) {
  return std::make_unique<CylinderObstacle>(point, axis, radius);
}
std::unique_ptr<Obstacle> make_expression_obstacle(const Expression& distance, double length_scale) {
  return std::make_unique<ExpressionObstacle>(distance, length_scale);
}

namespace {

std::unique_ptr<Obstacle> make_exact_obstacle(const ObstacleSpec& s) {
  if (s.type == "plane") return make_plane_obstacle(s.point, s.normal);
  if (s.type == "sphere") return make_sphere_obstacle(s.centre, s.radius);
  if (s.type == "cylinder") return make_cylinder_obstacle(s.point, s.axis, s.radius);
  if (s.type == "distance") return make_expression_obstacle(Expression(s.distance), 1.0);
  if (s.type == "stl") return make_stl_obstacle(s.file);
  if (s.type == "surface") return make_surface_mesh_obstacle(s.file);
  if (s.type == "level-set") return std::make_unique<LevelSetGridObstacle>(LevelSetGridObstacle::read(s.file));
  throw std::invalid_argument("unknown obstacle type '" + s.type +
                              "' (known: plane, sphere, cylinder, distance, stl, surface, level-set)");
}

}  // namespace

std::unique_ptr<Obstacle> make_obstacle(const ObstacleSpec& s) {
  std::unique_ptr<Obstacle> exact = make_exact_obstacle(s);
  if (s.grid_cells == std::array<int, 3>{0, 0, 0}) return exact;
  return std::make_unique<LevelSetGridObstacle>(*exact, s.grid_lower, s.grid_upper, s.grid_cells);
}

}  // namespace cmg::contact
