#include "transfer/detail/gap_derivatives.hh"

#include <algorithm>
#include <optional>

#include "grid/reference_element.hh"
#include "transfer/detail/second_order_dual.hh"

namespace cmg::transfer {

namespace {

using Block = Dual2<12>;  // one face's node coordinates (≤ 4 nodes × 3)
using BlockVec = Dual2Vec<12>;

/// Σ_a c_a y_a over a face's nodes, linear in its block of coordinates.
BlockVec linear(const double* c, int n, int d, const std::array<Vec3, 4>& y) {
  BlockVec r;
  for (int comp = 0; comp < d; ++comp)
    for (int a = 0; a < n; ++a) {
      r[comp].v += c[a] * y[a][comp];
      r[comp].g[a * d + comp] = c[a];
    }
  return r;
}

/// The tangents ∂x/∂ξ₁, ∂x/∂ξ₂ of face g at ξ.
std::array<BlockVec, 2> tangents(const FaceGeometry& g, const Vec2& xi) {
  double N[4], d1[4], d2[4];
  Vec2 dN[4];
  face_shape(g.shape, xi, N, dN);
  for (int a = 0; a < g.n; ++a) d1[a] = dN[a][0], d2[a] = dN[a][1];
  return {linear(d1, g.n, g.dim, g.X), linear(d2, g.n, g.dim, g.X)};
}

/// The slave's area element J = |∂x/∂ξ₁ × ∂x/∂ξ₂| (2D |∂x/∂ξ|) at ξ.
Block area_element(const FaceGeometry& g, const Vec2& xi) {
  const auto [t1, t2] = tangents(g, xi);
  if (g.dim == 2) return sqrt(dot(t1, t1, 2));
  const BlockVec n = cross(t1, t2);
  return sqrt(dot(n, n, 3));
}

/// The master face's unnormalised normal at η.
BlockVec master_normal(const FaceGeometry& g, const Vec2& eta) {
  const auto [u1, u2] = tangents(g, eta);
  if (g.dim == 2) return {u1[1], -1.0 * u1[0], Block()};
  return cross(u1, u2);
}

bool affine(grid::Shape s) { return s == grid::Shape::line2 || s == grid::Shape::tri3; }

/// The variables of one (slave face, master face) pair: the slave face's
/// node coordinates, then the master face's, d each.
struct PairLayout {
  int d, ns, nm;
  int master_offset() const { return ns * d; }
  int size() const { return (ns + nm) * d; }
};

/// Adds one point's f = w β α to grad and hess (the layout's size), where
/// β = Σ_r λ_r φ_r(ξ) n_r·n_h(ξ) (normals held fixed) and Φ(x) − x = α n_h:
/// the ray from x_s(ξ) along n_h meets the master face's plane through
/// x_m(η), α = m·(x_m(η) − x_s(ξ)) / m·n_h (m the master normal). w carries
/// the slave area element J of the current state, so f = (w/J) β J α.
///
/// By the chain rule through seven intermediate quantities q = (J, m,
/// diff = x_m(η) − x_s(ξ)) with F(q) = J α: ∇²f = Qᵀ F_qq Q + Σ_i F_qi ∇²q_i,
/// Q = ∂q/∂v; diff is linear in the coordinates, J and m have second
/// derivatives in one block each. J and m are passed in where they are
/// constant on the face (affine faces).
void add_point(const PairLayout& L, const FaceGeometry& gs, const FaceGeometry& gm, const GapPoint& q, double beta,
               const Block* J_face, const BlockVec* m_face, double* grad, double* hess) {
  const int d = L.d, nv = L.size(), nx = L.ns * d, ny = L.nm * d, om = L.master_offset();
  const Vec2 xi(q.xi[0], q.xi[1]), eta(q.eta[0], q.eta[1]);
  double N[4], Nm[4];
  face_shape(gs.shape, xi, N);
  face_shape(gm.shape, eta, Nm);
  Block J_point;
  BlockVec m_point;
  if (!J_face) J_point = area_element(gs, xi);
  if (!m_face) m_point = master_normal(gm, eta);
  const Block& J = J_face ? *J_face : J_point;
  const BlockVec& m = m_face ? *m_face : m_point;
  Vec3 nh = Vec3::Zero(), diff = Vec3::Zero(), mv = Vec3::Zero();
  for (int a = 0; a < L.ns; ++a) nh += N[a] * gs.nn[a], diff -= N[a] * gs.X[a];
  for (int k = 0; k < L.nm; ++k) diff += Nm[k] * gm.X[k];
  for (int c = 0; c < d; ++c) mv[c] = m[c].v;
  for (int c = d; c < 3; ++c) diff[c] = nh[c] = 0.0;
  // F = J α in q = (J, m, diff) at (0, 1..3, 4..6): with A = m·diff and
  // B = m·n_h, α = A/B, ∂α = (∂A − α ∂B)/B, ∂²α = (∂²A − ∂α∂Bᵀ − ∂B∂αᵀ)/B
  // (∂²B = 0: n_h is fixed).
  const double A = mv.dot(diff), B = mv.dot(nh), alpha = A / B, Jv = J.v;
  double da[7] = {}, dB[7] = {}, Fg[7], Fh[49];
  for (int c = 0; c < d; ++c) {
    da[1 + c] = (diff[c] - alpha * nh[c]) / B;
    da[4 + c] = mv[c] / B;
    dB[1 + c] = nh[c];
  }
  for (int p = 0; p < 7; ++p)
    for (int r = 0; r < 7; ++r) Fh[p * 7 + r] = -Jv * (da[p] * dB[r] + dB[p] * da[r]) / B;
  for (int c = 0; c < d; ++c) Fh[(1 + c) * 7 + 4 + c] += Jv / B, Fh[(4 + c) * 7 + 1 + c] += Jv / B;
  for (int p = 0; p < 7; ++p) {
    Fg[p] = Jv * da[p];
    Fh[p] += da[p];  // ∂²F/∂J∂q_p
    Fh[p * 7] += da[p];
  }
  Fg[0] = alpha;
  const double scale = q.w * beta / Jv;
  // Q = ∂q/∂v by columns: a slave coordinate enters J and diff_c, a master
  // coordinate m and diff_c.
  int rows[24][4], cnt[24];
  double vals[24][4];
  for (int c = 0; c < d; ++c) {
    for (int a = 0; a < L.ns; ++a) {
      const int x = a * d + c;
      rows[x][0] = 0, vals[x][0] = J.g[x], rows[x][1] = 4 + c, vals[x][1] = -N[a], cnt[x] = 2;
    }
    for (int k = 0; k < L.nm; ++k) {
      const int y = om + k * d + c;
      cnt[y] = 0;
      for (int e = 0; e < d; ++e) rows[y][cnt[y]] = 1 + e, vals[y][cnt[y]++] = m[e].g[k * d + c];
      rows[y][cnt[y]] = 4 + c, vals[y][cnt[y]++] = Nm[k];
    }
  }
  double FQ[7][24];  // scale F_qq Q
  for (int j = 0; j < nv; ++j)
    for (int p = 0; p < 7; ++p) {
      double sum = 0.0;
      for (int t = 0; t < cnt[j]; ++t) sum += Fh[p * 7 + rows[j][t]] * vals[j][t];
      FQ[p][j] = scale * sum;
    }
  for (int i = 0; i < nv; ++i) {
    double gi = 0.0;
    for (int t = 0; t < cnt[i]; ++t) gi += vals[i][t] * Fg[rows[i][t]];
    grad[i] += scale * gi;
    for (int j = i; j < nv; ++j) {
      double sum = 0.0;
      for (int t = 0; t < cnt[i]; ++t) sum += vals[i][t] * FQ[rows[i][t]][j];
      hess[i * nv + j] += sum;
      if (j != i) hess[j * nv + i] += sum;
    }
  }
  const double fJ = scale * Fg[0];
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < nx; ++j) hess[i * nv + j] += fJ * J.h[i * 12 + j];
  for (int i = 0; i < ny; ++i)
    for (int j = 0; j < ny; ++j) {
      double s = 0.0;
      for (int c = 0; c < d; ++c) s += Fg[1 + c] * m[c].h[i * 12 + j];
      hess[(om + i) * nv + om + j] += scale * s;
    }
}

}  // namespace

WeightedGapDerivatives weighted_gap_derivatives(const Surface& slave, const Surface& master,
                                                const std::vector<grid::Point>& normals,
                                                const std::vector<GapPoint>& points,
                                                const std::vector<double>& lambda) {
  const int d = slave.dim, ns_nodes = slave.n_nodes();
  const PairLayout L{d, slave.nodes_per_face(), master.nodes_per_face()};
  const int nv = L.size(), om = L.master_offset();
  const long n = static_cast<long>(ns_nodes + master.n_nodes()) * d;
  std::vector<Eigen::Triplet<double>> t;
  WeightedGapDerivatives out;
  out.gradient.assign(n, 0.0);
  std::vector<double> grad(nv), hess(static_cast<std::size_t>(nv) * nv);
  std::vector<int> dof(nv);  // a pair's variables → the coupling's numbering
  for (std::size_t i = 0; i < points.size();) {
    const int s = points[i].slave_face, mf = points[i].master_face;
    const FaceGeometry gs = FaceGeometry::of(slave, s, &normals);
    const FaceGeometry gm = FaceGeometry::of(master, mf);
    const std::optional<Block> J_face =
        affine(gs.shape) ? std::optional<Block>(area_element(gs, gs.centre())) : std::nullopt;
    const std::optional<BlockVec> m_face =
        affine(gm.shape) ? std::optional<BlockVec>(master_normal(gm, gm.centre())) : std::nullopt;
    std::fill(grad.begin(), grad.end(), 0.0);
    std::fill(hess.begin(), hess.end(), 0.0);
    bool any = false;
    for (; i < points.size() && points[i].slave_face == s && points[i].master_face == mf; ++i) {
      const GapPoint& q = points[i];
      double N[4];
      face_shape(gs.shape, Vec2(q.xi[0], q.xi[1]), N);
      Vec3 nh = Vec3::Zero();
      for (int a = 0; a < L.ns; ++a) nh += N[a] * gs.nn[a];
      double beta = 0.0;  // Σ_r λ_r φ_r n_r·n_h
      for (int r = 0; r < q.n_rows; ++r) {
        const double c = lambda[q.row[r]] * q.phi[r];
        if (c == 0.0) continue;
        const grid::Point& v = normals[q.row[r]];
        beta += c * (v[0] * nh[0] + v[1] * nh[1] + v[2] * nh[2]);
      }
      if (beta == 0.0) continue;
      add_point(L, gs, gm, q, beta, J_face ? &*J_face : nullptr, m_face ? &*m_face : nullptr, grad.data(), hess.data());
      any = true;
    }
    if (!any) continue;
    for (int a = 0; a < L.ns; ++a)
      for (int c = 0; c < d; ++c) dof[a * d + c] = slave.face_node(s, a) * d + c;
    for (int k = 0; k < L.nm; ++k)
      for (int c = 0; c < d; ++c) dof[om + k * d + c] = (ns_nodes + master.face_node(mf, k)) * d + c;
    for (int r = 0; r < nv; ++r) {
      out.gradient[dof[r]] += grad[r];
      for (int c = 0; c < nv; ++c) t.emplace_back(dof[r], dof[c], hess[r * nv + c]);
    }
  }
  out.hessian.resize(n, n);
  out.hessian.setFromTriplets(t.begin(), t.end());
  return out;
}

}  // namespace cmg::transfer
