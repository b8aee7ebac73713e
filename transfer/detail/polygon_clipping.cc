#include "transfer/detail/polygon_clipping.hh"

#include <algorithm>
#include <cmath>

namespace cmg::transfer {

namespace {

double polygon_area2(const std::vector<PlanePoint>& p) {
  double a2 = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto& u = p[k];
    const auto& v = p[(k + 1) % p.size()];
    a2 += u[0] * v[1] - u[1] * v[0];
  }
  return a2;
}

// Keeps the part of the convex polygon `in` left of the line e0 → e1.
// A cut point is p + t (q − p) with t = s_p / (s_p − s_q) computed from the
// same two side values that decided the cut, so 0 ≤ t ≤ 1 in floating
// point: the point lies on the edge pq whatever the rounding. That makes the
// clip backward stable when edges of the two triangles are (nearly)
// collinear, which non-matching structured meshes produce all the time.
void clip(const std::vector<PlanePoint>& in, const PlanePoint& e0, const PlanePoint& e1, std::vector<PlanePoint>& out) {
  out.clear();
  const double dx = e1[0] - e0[0], dy = e1[1] - e0[1];
  auto side = [&](const PlanePoint& p) { return dx * (p[1] - e0[1]) - dy * (p[0] - e0[0]); };
  const std::size_t n = in.size();
  for (std::size_t k = 0; k < n; ++k) {
    const PlanePoint& p = in[k];
    const PlanePoint& q = in[(k + 1) % n];
    const double sp = side(p), sq = side(q);
    if (sp >= 0) out.push_back(p);
    if ((sp > 0 && sq < 0) || (sp < 0 && sq > 0)) {
      const double t = sp / (sp - sq);
      out.push_back({p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])});
    }
  }
}

}  // namespace

double signed_area2(const PlaneTriangle& t) {
  return (t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[1][1] - t[0][1]) * (t[2][0] - t[0][0]);
}

void intersect_triangles(const PlaneTriangle& a, const PlaneTriangle& b, std::vector<PlanePoint>& out) {
  out.clear();
  // Cheap rejection by bounding boxes.
  for (int j = 0; j < 2; ++j) {
    const double alo = std::min({a[0][j], a[1][j], a[2][j]}), ahi = std::max({a[0][j], a[1][j], a[2][j]});
    const double blo = std::min({b[0][j], b[1][j], b[2][j]}), bhi = std::max({b[0][j], b[1][j], b[2][j]});
    if (ahi < blo || bhi < alo) return;
  }
  const double sa = signed_area2(a), sb = signed_area2(b);
  if (sa == 0 || sb == 0) return;
  // a, counterclockwise, clipped by the three edges of b, counterclockwise.
  std::vector<PlanePoint> poly = {a[0], sa > 0 ? a[1] : a[2], sa > 0 ? a[2] : a[1]};
  const PlaneTriangle cb = {b[0], sb > 0 ? b[1] : b[2], sb > 0 ? b[2] : b[1]};
  for (int k = 0; k < 3 && poly.size() >= 3; ++k) {
    clip(poly, cb[k], cb[(k + 1) % 3], out);
    poly.swap(out);
  }
  out.swap(poly);
  // Touching at an edge or a vertex: a polygon of no area (up to round-off
  // of the side values) is no intersection.
  const double tiny = 1e-14 * std::min(std::fabs(sa), std::fabs(sb));
  if (out.size() < 3 || !(polygon_area2(out) > tiny)) out.clear();
}

bool split_quadrilateral(const std::array<PlanePoint, 4>& q, std::array<PlaneTriangle, 2>& out) {
  const PlaneTriangle t[4] = {{q[0], q[1], q[2]}, {q[0], q[2], q[3]}, {q[0], q[1], q[3]}, {q[1], q[2], q[3]}};
  double s[4];
  for (int k = 0; k < 4; ++k) s[k] = signed_area2(t[k]);
  // A diagonal lies inside iff the two triangles it makes have the same
  // (non-zero) orientation; prefer the better shaped split.
  const bool d02 = s[0] * s[1] > 0, d13 = s[2] * s[3] > 0;
  if (!d02 && !d13) return false;
  const bool use02 =
      d02 && (!d13 || std::min(std::fabs(s[0]), std::fabs(s[1])) >= std::min(std::fabs(s[2]), std::fabs(s[3])));
  out = use02 ? std::array<PlaneTriangle, 2>{t[0], t[1]} : std::array<PlaneTriangle, 2>{t[2], t[3]};
  return true;
}

}  // namespace cmg::transfer
