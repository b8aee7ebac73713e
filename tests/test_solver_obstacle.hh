// Hand-built box-constrained test problems for the monotone solvers:
//  * the 2D obstacle problem −Δu = f in (0,1)², u = 0 on the boundary,
//    ψ_lo ≤ u (≤ ψ_hi), by 5-point finite differences on an n×n node grid,
//    with bilinear-interpolation prolongations (weights 1, ½, ¼) between
//    grids of 2^l (n0 − 1) + 1 nodes per direction;
//  * a 2D/3D elastic block pushed onto a curved rigid obstacle (Signorini,
//    one bounded component per contact node) and a trust-region-like box
//    |u_i| ≤ δ on every component, built from test_solver_problems.hh.
// Dirichlet dofs are given as lo = hi; in the FD problem A has identity rows
// there, in the elasticity problems A is the unmodified stiffness matrix
// (the solvers never read fixed rows).
#pragma once

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "solver/block_diagonal.hh"
#include "solver/box_problem.hh"
#include "test_solver_problems.hh"

namespace cmg::solver::testing {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct BoxTestProblem {
  int n = 0;  ///< nodes per direction on the finest grid
  int bs = 1;
  Matrix A;
  Vector b, lo, hi;
  std::vector<Matrix> P;
  BoxConstrainedProblem problem() const { return BoxConstrainedProblem(A, b, lo, hi, bs); }
};

/// Bilinear interpolation from n_coarse to 2·n_coarse − 1 nodes per direction.
inline Matrix bilinear_prolongation(int n_coarse) {
  const int nc = n_coarse, nf = 2 * nc - 1;
  std::vector<Eigen::Triplet<double>> t;
  for (int j = 0; j < nf; ++j)
    for (int i = 0; i < nf; ++i) {
      const int fi = j * nf + i;
      const int ci[2] = {i / 2, i / 2 + 1}, cj[2] = {j / 2, j / 2 + 1};
      const double wi[2] = {i % 2 ? 0.5 : 1.0, 0.5}, wj[2] = {j % 2 ? 0.5 : 1.0, 0.5};
      for (int b = 0; b < (j % 2 ? 2 : 1); ++b)
        for (int a = 0; a < (i % 2 ? 2 : 1); ++a) t.emplace_back(fi, cj[b] * nc + ci[a], wi[a] * wj[b]);
    }
  Matrix P(static_cast<long>(nf) * nf, static_cast<long>(nc) * nc);
  P.setFromTriplets(t.begin(), t.end());
  P.makeCompressed();
  return P;
}

/// The obstacle problem with f = force, lower obstacle
/// ψ_lo = 0.3 − 2((x−½)² + (y−½)²) (a paraboloid bump) and, if two_sided,
/// an upper obstacle ψ_hi = max(ψ_lo + 0.05, −0.1), active in a ring near the
/// boundary where the membrane would otherwise rise towards u = 0.
inline BoxTestProblem obstacle_problem(int n0, int L, double force = -10.0, bool two_sided = false) {
  BoxTestProblem p;
  const int n = fine_n(n0, L);
  p.n = n;
  const double h = 1.0 / (n - 1), s = 1.0 / (h * h);
  const long N = static_cast<long>(n) * n;
  std::vector<Eigen::Triplet<double>> t;
  p.b.resize(N);
  p.lo.resize(N);
  p.hi.resize(N);
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const long k = static_cast<long>(j) * n + i;
      const double x = i * h, y = j * h;
      if (i == 0 || j == 0 || i == n - 1 || j == n - 1) {
        t.emplace_back(k, k, 1.0);
        p.b[k] = p.lo[k] = p.hi[k] = 0.0;
        continue;
      }
      t.emplace_back(k, k, 4.0 * s);
      const int nb[4][2] = {{i - 1, j}, {i + 1, j}, {i, j - 1}, {i, j + 1}};
      for (const auto& q : nb) {
        const bool boundary = q[0] == 0 || q[1] == 0 || q[0] == n - 1 || q[1] == n - 1;
        if (!boundary) t.emplace_back(k, static_cast<long>(q[1]) * n + q[0], -s);
      }
      p.b[k] = force;
      p.lo[k] = 0.3 - 2.0 * ((x - 0.5) * (x - 0.5) + (y - 0.5) * (y - 0.5));
      p.hi[k] = two_sided ? std::max(p.lo[k] + 0.05, -0.1) : kInf;
    }
  p.A.resize(N, N);
  p.A.setFromTriplets(t.begin(), t.end());
  p.A.makeCompressed();
  int nc = n0;
  for (int l = 1; l <= L; ++l) {
    p.P.push_back(bilinear_prolongation(nc));
    nc = 2 * nc - 1;
  }
  return p;
}

/// Elastic block on [0,1]^dim, clamped at the top face (last coordinate = 1)
/// with a prescribed displacement −push in the last component, pressed onto
/// the rigid obstacle below the bottom face: u_last ≥ −(gap0 + |x − ½|²).
/// If trust_region > 0, every free component is additionally boxed by
/// |u_i| ≤ trust_region (several bounded components per block).
inline BoxTestProblem contact_problem(int dim, int n0, int L, double push = 0.1, double trust_region = 0.0) {
  BoxTestProblem p;
  const Grid g{dim, fine_n(n0, L)};
  p.n = g.n;
  p.bs = dim;
  p.A = assemble(g, Pde::elasticity, 1.0, 1.0);
  const long N = p.A.rows();
  p.b = Vector::Zero(N);
  p.lo = Vector::Constant(N, -kInf);
  p.hi = Vector::Constant(N, kInf);
  const int last = dim - 1;
  for (long node = 0; node < g.nodes(); ++node) {
    const auto c = g.coords(node);
    if (trust_region > 0.0)
      for (int a = 0; a < dim; ++a) {
        p.lo[dim * node + a] = -trust_region;
        p.hi[dim * node + a] = trust_region;
      }
    if (c[last] == g.n - 1) {
      for (int a = 0; a < dim; ++a) p.lo[dim * node + a] = p.hi[dim * node + a] = 0.0;
      p.lo[dim * node + last] = p.hi[dim * node + last] = -push;
    } else if (c[last] == 0) {
      double r2 = 0.0;
      for (int a = 0; a < last; ++a) r2 += std::pow(c[a] * g.h() - 0.5, 2);
      p.lo[dim * node + last] = std::max(p.lo[dim * node + last], -(0.02 + r2));
    }
  }
  p.P = prolongations(dim, n0, L, dim);
  return p;
}

/// Owner ("process") of each node of a grid with n nodes per direction
/// (first coordinate fastest): `parts` slabs along the first coordinate.
inline std::vector<int> slab_owners(long n_nodes, int n, int parts) {
  std::vector<int> owner(n_nodes);
  for (long k = 0; k < n_nodes; ++k) owner[k] = static_cast<int>(k % n) * parts / n;
  return owner;
}

/// An ℓ1-style dominating diagonal (DESIGN.md "Room for what comes next"):
/// the diagonal blocks of A plus, on each row's diagonal entry, Σ|A_ij| over
/// the columns j whose node has another owner than the row's.
inline BlockDiagonal l1_diagonal(const Matrix& A, int bs, const std::vector<int>& owner) {
  const BlockDiagonal D(A, bs);
  const int bb = bs * bs;
  std::vector<double> blocks(static_cast<size_t>(D.n_blocks()) * bb);
  for (int i = 0; i < D.n_blocks(); ++i) std::copy(D.block(i), D.block(i) + bb, &blocks[static_cast<size_t>(i) * bb]);
  for (int row = 0; row < A.rows(); ++row) {
    const int node = row / bs, a = row % bs;
    for (Matrix::InnerIterator it(A, row); it; ++it)
      if (owner[it.col() / bs] != owner[node])
        blocks[static_cast<size_t>(node) * bb + a * bs + a] += std::abs(it.value());
  }
  return BlockDiagonal::from_blocks(std::move(blocks), bs);
}

}  // namespace cmg::solver::testing
