#include "solver/smoothed_aggregation.hh"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace cmg::solver {

namespace {

// The strong node graph: node j is a strong neighbour of node i (both
// live, j ≠ i) when |A_ij|_F² ≥ θ² |A_ii|_F |A_jj|_F.
struct NodeGraph {
  std::vector<int> start, adjacent;
  std::vector<double> strength;  // |A_ij|_F² of each adjacency, for attaching
};

NodeGraph strong_graph(const Matrix& A, int bs, const std::vector<char>& live, double theta) {
  const int nodes = static_cast<int>(A.rows()) / bs;
  std::vector<double> diag(nodes, 0.0), acc(nodes, 0.0);
  std::vector<int> touched;
  NodeGraph g;
  g.start.assign(nodes + 1, 0);
  // Pass 1: the diagonal block norms.
  for (int i = 0; i < nodes; ++i)
    for (int r = i * bs; r < (i + 1) * bs; ++r)
      for (int k = A.outerIndexPtr()[r]; k < A.outerIndexPtr()[r + 1]; ++k)
        if (A.innerIndexPtr()[k] / bs == i) diag[i] += A.valuePtr()[k] * A.valuePtr()[k];
  const double theta2 = theta * theta;
  for (int i = 0; i < nodes; ++i) {
    if (live[i]) {
      for (int r = i * bs; r < (i + 1) * bs; ++r)
        for (int k = A.outerIndexPtr()[r]; k < A.outerIndexPtr()[r + 1]; ++k) {
          const int j = A.innerIndexPtr()[k] / bs;
          if (j == i || !live[j]) continue;
          if (acc[j] == 0.0) touched.push_back(j);
          acc[j] += A.valuePtr()[k] * A.valuePtr()[k] + 1e-300;  // structural entries count
        }
      std::sort(touched.begin(), touched.end());
      for (int j : touched) {
        if (acc[j] >= theta2 * std::sqrt(diag[i] * diag[j])) {
          g.adjacent.push_back(j);
          g.strength.push_back(acc[j]);
        }
        acc[j] = 0.0;
      }
      touched.clear();
    }
    g.start[i + 1] = static_cast<int>(g.adjacent.size());
  }
  return g;
}

// The three greedy passes of Vaněk, Mandel & Brezina (1996), Sec. 5:
// aggregates of whole untouched neighbourhoods, the remaining nodes attached
// to the aggregate they are most strongly connected to, and what is still
// left grouped with its free neighbours. Dead nodes get -1.
std::vector<int> aggregate(const NodeGraph& g, const std::vector<char>& live, int& n_aggregates) {
  const int nodes = static_cast<int>(live.size());
  std::vector<int> agg(nodes, -1);
  n_aggregates = 0;
  for (int i = 0; i < nodes; ++i) {
    if (!live[i] || agg[i] >= 0) continue;
    bool free = true;
    for (int k = g.start[i]; k < g.start[i + 1] && free; ++k) free = agg[g.adjacent[k]] < 0;
    if (!free) continue;
    agg[i] = n_aggregates;
    for (int k = g.start[i]; k < g.start[i + 1]; ++k) agg[g.adjacent[k]] = n_aggregates;
    ++n_aggregates;
  }
  const std::vector<int> first = agg;
  for (int i = 0; i < nodes; ++i) {
    if (!live[i] || agg[i] >= 0) continue;
    double best = -1.0;
    for (int k = g.start[i]; k < g.start[i + 1]; ++k)
      if (first[g.adjacent[k]] >= 0 && g.strength[k] > best) {
        best = g.strength[k];
        agg[i] = first[g.adjacent[k]];
      }
  }
  for (int i = 0; i < nodes; ++i) {
    if (!live[i] || agg[i] >= 0) continue;
    agg[i] = n_aggregates;
    for (int k = g.start[i]; k < g.start[i + 1]; ++k)
      if (agg[g.adjacent[k]] < 0) agg[g.adjacent[k]] = n_aggregates;
    ++n_aggregates;
  }
  return agg;
}

// ρ(D⁻¹A) on the unmasked dofs, by power iteration on the symmetric
// D^{-1/2} A D^{-1/2} (its Rayleigh quotient from below, so a 5 % margin).
double jacobi_spectral_radius(const Matrix& A, const Vector& inv_diag, const DofMask& masked, int iterations) {
  const long n = A.rows();
  Vector v(n), w(n);
  // A pseudo-random start: a smooth one would reach the top of the
  // spectrum (the oscillatory modes) too slowly and underestimate ρ.
  unsigned long state = 88172645463325252ul;
  for (long i = 0; i < n; ++i) {
    state ^= state << 13, state ^= state >> 7, state ^= state << 17;
    v[i] = masked[i] ? 0.0 : static_cast<double>(state >> 11) / 9007199254740992.0 - 0.5;
  }
  double rho = 0.0;
  const Vector s = inv_diag.cwiseSqrt();
  for (int it = 0; it < iterations; ++it) {
    const double norm = v.norm();
    if (!(norm > 0.0)) break;
    v /= norm;
    w = s.asDiagonal() * (A * (s.asDiagonal() * v));
    for (long i = 0; i < n; ++i)
      if (masked[i]) w[i] = 0.0;
    rho = v.dot(w);
    v.swap(w);
  }
  return 1.05 * rho;
}

}  // namespace

AggregationLevel smoothed_aggregation(const Matrix& A, int bs, const Eigen::MatrixXd& near_null, const DofMask& masked,
                                      const AggregationOptions& options) {
  const long n = A.rows();
  if (bs < 1 || n % bs != 0 || A.cols() != n || near_null.rows() != n || near_null.cols() < 1 ||
      static_cast<long>(masked.size()) != n)
    throw std::invalid_argument("smoothed_aggregation: matrix " + std::to_string(n) + "x" + std::to_string(A.cols()) +
                                ", block size " + std::to_string(bs) + ", near-null space " +
                                std::to_string(near_null.rows()) + "x" + std::to_string(near_null.cols()) +
                                ", mask of " + std::to_string(masked.size()));
  const int nodes = static_cast<int>(n / bs);
  const int k = static_cast<int>(near_null.cols());
  const int per_aggregate = (k + bs - 1) / bs * bs;  // whole blocks on the coarse level
  std::vector<char> live(nodes, 0);
  for (long i = 0; i < n; ++i)
    if (!masked[i]) live[i / bs] = 1;

  const NodeGraph graph = strong_graph(A, bs, live, options.strength_threshold);
  AggregationLevel out;
  const std::vector<int> agg = aggregate(graph, live, out.aggregates);
  const int nc = out.aggregates * per_aggregate;

  // The tentative prolongation, aggregate by aggregate.
  std::vector<std::vector<int>> members(out.aggregates);
  for (int i = 0; i < nodes; ++i)
    if (agg[i] >= 0) members[agg[i]].push_back(i);
  out.near_null = Eigen::MatrixXd::Zero(nc, k);
  std::vector<Eigen::Triplet<double, int>> entries;
  entries.reserve(static_cast<std::size_t>(n) * k);
  std::vector<int> rows;
  for (int a = 0; a < out.aggregates; ++a) {
    rows.clear();
    for (int node : members[a])
      for (int c = 0; c < bs; ++c)
        if (!masked[node * bs + c]) rows.push_back(node * bs + c);
    const int m = static_cast<int>(rows.size());
    Eigen::MatrixXd Q(m, k);
    for (int r = 0; r < m; ++r) Q.row(r) = near_null.row(rows[r]);
    Eigen::MatrixXd R = Eigen::MatrixXd::Zero(k, k);
    for (int j = 0; j < k; ++j) {
      const double original = Q.col(j).norm();
      for (int pass = 0; pass < 2; ++pass)  // twice is enough (Kahan–Parlett)
        for (int i = 0; i < j; ++i) {
          const double h = Q.col(i).dot(Q.col(j));
          R(i, j) += h;
          Q.col(j) -= h * Q.col(i);
        }
      const double norm = Q.col(j).norm();
      if (norm > 1e-10 * original && norm > 0.0) {
        R(j, j) = norm;
        Q.col(j) /= norm;
      } else {
        Q.col(j).setZero();  // dependent on this aggregate: a dead coarse dof
        R.row(j).setZero();
      }
    }
    out.near_null.block(a * per_aggregate, 0, k, k) = R;
    for (int r = 0; r < m; ++r)
      for (int j = 0; j < k; ++j)
        if (Q(r, j) != 0.0) entries.emplace_back(rows[r], a * per_aggregate + j, Q(r, j));
  }
  Matrix tentative(n, nc);
  tentative.setFromTriplets(entries.begin(), entries.end());

  // Prolongation smoothing: P = P_t − ω D⁻¹ A P_t, masked rows cut.
  Vector inv_diag = Vector::Zero(n);
  for (long i = 0; i < n; ++i) {
    const double d = A.coeff(i, i);
    if (!masked[i] && d > 0.0) inv_diag[i] = 1.0 / d;
  }
  const double rho = jacobi_spectral_radius(A, inv_diag, masked, options.power_iterations);
  const double omega = rho > 0.0 ? options.smoothing_factor / rho : 0.0;
  const Vector scale = omega * inv_diag;
  Matrix AP = A * tentative;
  AP = scale.asDiagonal() * AP;
  Matrix P = tentative - AP;
  for (long i = 0; i < n; ++i)
    if (masked[i])
      for (Matrix::InnerIterator it(P, i); it; ++it) it.valueRef() = 0.0;
  P.prune(0.0);
  P.makeCompressed();
  out.prolongation.swap(P);
  return out;
}

}  // namespace cmg::solver
