#include "contact/rigid_motion.hh"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace cmg::contact {
namespace {

using grid::Point;

double dot(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

Point unit_axis(const Point& a) {
  const double n = std::sqrt(dot(a, a));
  if (!(n > 0)) throw std::runtime_error("rigid motion: the rotation axis must be a non-zero vector");
  return {a[0] / n, a[1] / n, a[2] / n};
}

// Rodrigues' formula: v rotated by angle about the unit axis a.
Point rodrigues(const Point& v, const Point& a, double angle) {
  const double c = std::cos(angle), s = std::sin(angle), ad = dot(a, v);
  const Point cr{a[1] * v[2] - a[2] * v[1], a[2] * v[0] - a[0] * v[2], a[0] * v[1] - a[1] * v[0]};
  return {v[0] * c + cr[0] * s + a[0] * ad * (1 - c), v[1] * c + cr[1] * s + a[1] * ad * (1 - c),
          v[2] * c + cr[2] * s + a[2] * ad * (1 - c)};
}

}  // namespace

bool RigidMotion::moves() const { return translation != Point{0, 0, 0} || angle != 0.0 || !path.empty(); }

void RigidMotion::check_path() const {
  double last = 0.0;
  for (std::size_t k = 0; k < path.size(); ++k) {
    const auto& p = path[k];
    if (!(std::isfinite(p[0]) && std::isfinite(p[1]) && std::isfinite(p[2]) && std::isfinite(p[3])))
      throw std::invalid_argument(fmt::format("path knot {} is not finite", k + 1));
    if (!(p[0] > last) || p[0] > 1.0)
      throw std::invalid_argument(
          fmt::format("path knot {} is at load {:g}: the loads must increase in (0, 1] (the previous knot is at {:g})",
                      k + 1, p[0], last));
    last = p[0];
  }
  if (!path.empty() && last != 1.0)
    throw std::invalid_argument(fmt::format("the path ends at load {:g}: its last knot must be at load 1", last));
}

Point RigidMotion::translation_at(double t) const {
  if (path.empty()) return {t * translation[0], t * translation[1], t * translation[2]};
  double t0 = 0.0;
  Point a{0, 0, 0};
  for (const auto& k : path) {
    const Point b{k[1], k[2], k[3]};
    if (t <= k[0]) {
      const double w = (t - t0) / (k[0] - t0);
      return {a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])};
    }
    t0 = k[0];
    a = b;
  }
  return a;
}

Point RigidMotion::to_reference(const Point& y, double t) const {
  const Point T = translation_at(t);
  const Point v{y[0] - centre[0] - T[0], y[1] - centre[1] - T[1], y[2] - centre[2] - T[2]};
  if (angle == 0.0) return {v[0] + centre[0], v[1] + centre[1], v[2] + centre[2]};
  const Point r = rodrigues(v, unit_axis(axis), -t * angle);
  return {r[0] + centre[0], r[1] + centre[1], r[2] + centre[2]};
}

Point RigidMotion::to_current(const Point& x, double t) const {
  const Point r = rotate({x[0] - centre[0], x[1] - centre[1], x[2] - centre[2]}, t);
  const Point T = translation_at(t);
  return {r[0] + centre[0] + T[0], r[1] + centre[1] + T[1], r[2] + centre[2] + T[2]};
}

Point RigidMotion::rotate(const Point& v, double t) const {
  if (angle == 0.0) return v;
  return rodrigues(v, unit_axis(axis), t * angle);
}

}  // namespace cmg::contact
