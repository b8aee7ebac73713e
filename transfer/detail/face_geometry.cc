#include "transfer/detail/face_geometry.hh"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

namespace cmg::transfer {

void face_shape(grid::Shape s, const Vec2& xi, double* N, Vec2* dN) {
  switch (s) {
    case grid::Shape::line2:
      N[0] = 0.5 * (1 - xi[0]);
      N[1] = 0.5 * (1 + xi[0]);
      if (dN) dN[0] = {-0.5, 0.0}, dN[1] = {0.5, 0.0};
      return;
    case grid::Shape::tri3:
      N[0] = 1 - xi[0] - xi[1];
      N[1] = xi[0];
      N[2] = xi[1];
      if (dN) dN[0] = {-1.0, -1.0}, dN[1] = {1.0, 0.0}, dN[2] = {0.0, 1.0};
      return;
    case grid::Shape::quad4: {
      static constexpr double sx[4] = {-1, 1, 1, -1}, sy[4] = {-1, -1, 1, 1};
      for (int k = 0; k < 4; ++k) {
        const double a = 1 + sx[k] * xi[0], b = 1 + sy[k] * xi[1];
        N[k] = 0.25 * a * b;
        if (dN) dN[k] = {0.25 * sx[k] * b, 0.25 * sy[k] * a};
      }
      return;
    }
    default:
      break;
  }
}

FaceGeometry FaceGeometry::of(const Surface& s, int f, const std::vector<grid::Point>* normals) {
  FaceGeometry g;
  g.shape = grid::shape_of(s.face_type);
  g.dim = s.dim;
  g.n = s.nodes_per_face();
  for (int k = 0; k < g.n; ++k) {
    const int p = s.face_node(f, k);
    const auto& x = s.x[p];
    g.X[k] = Vec3(x[0], x[1], x[2]);
    if (normals) {
      const auto& v = (*normals)[p];
      g.nn[k] = Vec3(v[0], v[1], v[2]);
    } else {
      g.nn[k].setZero();
    }
  }
  g.update_size();
  return g;
}

void FaceGeometry::eval(const Vec2& xi, double* N, Vec3& x, Vec3& t1, Vec3& t2) const {
  Vec2 dN[4];
  face_shape(shape, xi, N, dN);
  x.setZero(), t1.setZero(), t2.setZero();
  for (int k = 0; k < n; ++k) {
    x += N[k] * X[k];
    t1 += dN[k][0] * X[k];
    t2 += dN[k][1] * X[k];
  }
}

Vec3 FaceGeometry::point(const Vec2& xi) const {
  double N[4];
  face_shape(shape, xi, N);
  Vec3 x = Vec3::Zero();
  for (int k = 0; k < n; ++k) x += N[k] * X[k];
  return x;
}

Vec3 FaceGeometry::normal(const Vec2& xi) const {
  double N[4];
  Vec3 x, t1, t2;
  eval(xi, N, x, t1, t2);
  if (dim == 2) return Vec3(t1[1], -t1[0], 0.0);
  return t1.cross(t2);
}

Vec3 FaceGeometry::field_normal(const Vec2& xi) const {
  double N[4];
  face_shape(shape, xi, N);
  Vec3 v = Vec3::Zero();
  for (int k = 0; k < n; ++k) v += N[k] * nn[k];
  return v;
}

Vec2 FaceGeometry::centre() const { return shape == grid::Shape::tri3 ? Vec2(1.0 / 3, 1.0 / 3) : Vec2(0.0, 0.0); }

double FaceGeometry::size() const {
  Vec3 c = Vec3::Zero();
  for (int k = 0; k < n; ++k) c += X[k] / n;
  double h = 0;
  for (int k = 0; k < n; ++k) h += (X[k] - c).norm() / n;
  return h;
}

namespace {

constexpr int max_newton = 30;

// One Newton solve of F(ξ, t) = 0 in 2D (unknowns ξ₁, t; equations x, y) or
// 3D (ξ₁, ξ₂, t). `residual(xi, t, F, J)` fills F and J (3x3; in 2D only the
// columns 0 and 2 of the top two rows are used). `linear`: F is affine, one
// step solves it. Otherwise stop once a step is at round-off (1e-14), or
// small (1e-9) and quadratically smaller than the one before, so that the
// error left is ~ its square.
template <class Residual>
FaceProjection newton(const FaceGeometry& f, bool linear, Residual residual) {
  FaceProjection r;
  r.xi = f.centre();
  const double h = f.h;
  Eigen::Matrix3d J;
  Vec3 F;
  double last_step = 1.0;
  for (int it = 0; it < max_newton; ++it) {
    residual(r.xi, r.t, F, J);
    Vec3 step;
    if (f.dim == 2) {
      const double a = J(0, 0), b = J(0, 2), c = J(1, 0), d = J(1, 2);
      const double det = a * d - b * c, scale = std::max({std::fabs(a), std::fabs(b), std::fabs(c), std::fabs(d)});
      if (!(std::fabs(det) > 1e-14 * scale * scale)) return r;
      step = Vec3((d * F[0] - b * F[1]) / det, 0.0, (a * F[1] - c * F[0]) / det);
    } else {
      const double det = J.determinant(), scale = J.cwiseAbs().maxCoeff();
      if (!(std::fabs(det) > 1e-14 * scale * scale * scale)) return r;
      step = J.inverse() * F;
    }
    r.xi[0] -= step[0];
    r.xi[1] -= step[1];
    r.t -= step[2];
    if (!std::isfinite(r.xi[0] + r.xi[1] + r.t) || r.xi.cwiseAbs().maxCoeff() > 1e3) return r;
    // ξ is O(1); t is a length (or a multiple of |n_h| ≈ 1): scale by h.
    const double size = std::fabs(step[0]) + std::fabs(step[1]) + std::fabs(step[2]) / h;
    if (linear || size <= 1e-14 || (size <= 1e-9 && size <= 10 * last_step * last_step)) {
      r.converged = true;
      return r;
    }
    last_step = size;
  }
  // Newton stalled at the round-off level of large coordinates: accept.
  r.converged = last_step <= 1e-9;
  return r;
}

}  // namespace

FaceProjection intersect_ray(const FaceGeometry& f, const Vec3& o, const Vec3& d) {
  const bool linear = f.shape != grid::Shape::quad4;  // x(ξ) affine
  return newton(f, linear, [&](const Vec2& xi, double t, Vec3& F, Eigen::Matrix3d& J) {
    double N[4];
    Vec3 x, t1, t2;
    f.eval(xi, N, x, t1, t2);
    F = x - o - t * d;
    J.col(0) = t1;
    J.col(1) = t2;
    J.col(2) = -d;
  });
}

FaceProjection project_along_normal_field(const FaceGeometry& f, const Vec3& p) {
  return newton(f, false, [&](const Vec2& xi, double t, Vec3& F, Eigen::Matrix3d& J) {
    double N[4];
    Vec2 dN[4];
    face_shape(f.shape, xi, N, dN);
    Vec3 x = Vec3::Zero(), t1 = Vec3::Zero(), t2 = Vec3::Zero();
    Vec3 nh = Vec3::Zero(), dn1 = Vec3::Zero(), dn2 = Vec3::Zero();
    for (int k = 0; k < f.n; ++k) {
      x += N[k] * f.X[k];
      t1 += dN[k][0] * f.X[k];
      t2 += dN[k][1] * f.X[k];
      nh += N[k] * f.nn[k];
      dn1 += dN[k][0] * f.nn[k];
      dn2 += dN[k][1] * f.nn[k];
    }
    F = x + t * nh - p;
    J.col(0) = t1 + t * dn1;
    J.col(1) = t2 + t * dn2;
    J.col(2) = nh;
  });
}

}  // namespace cmg::transfer
