// Mesh-free test problems for the solver tests: P1 finite elements on the
// Freudenthal (Kuhn) triangulation of a structured grid of [0,1]^dim, with
// n nodes per direction. Every cube is split into dim! simplices along the
// main diagonal; halving the grid gives the Freudenthal triangulation again,
// so the P1 prolongation is: a fine node at a coarse node takes its value, a
// fine node at an edge midpoint takes the mean of the edge's two ends.
// In 2D the P1 Laplacian is the 5-point finite-difference stencil.
//
// Assembly is row-wise from one precomputed cube matrix (all cubes are
// congruent), so that 1e6-dof 3D elasticity assembles in about a second.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numeric>
#include <vector>

#include "solver/block_structure.hh"
#include "solver/types.hh"

namespace cmg::solver::testing {

enum class Pde { laplace, elasticity };

struct Grid {
  int dim = 2;
  int n = 3;  ///< nodes per direction
  long nodes() const { return static_cast<long>(std::pow(n, dim) + 0.5); }
  double h() const { return 1.0 / (n - 1); }
  long index(const std::array<int, 3>& c) const {
    long idx = 0;
    for (int a = dim - 1; a >= 0; --a) idx = idx * n + c[a];
    return idx;
  }
  std::array<int, 3> coords(long idx) const {
    std::array<int, 3> c{0, 0, 0};
    for (int a = 0; a < dim; ++a) {
      c[a] = static_cast<int>(idx % n);
      idx /= n;
    }
    return c;
  }
};

inline int block_size(Pde pde, int dim) { return pde == Pde::laplace ? 1 : dim; }

/// Stiffness of the unit-size cube scaled to spacing h: (2^dim·bs)² dense,
/// local vertex s ∈ {0,1}^dim numbered by its bit pattern.
inline std::vector<double> cube_matrix(int dim, Pde pde, double h, double lambda, double mu,
                                       std::vector<char>& structural) {
  const int nv = 1 << dim, bs = block_size(pde, dim), m = nv * bs;
  std::vector<double> K(static_cast<size_t>(m) * m, 0.0);
  structural.assign(static_cast<size_t>(nv) * nv, 0);
  std::array<int, 3> perm{0, 1, 2};
  int fact = 1;
  for (int k = 2; k <= dim; ++k) fact *= k;
  do {
    // Simplex vertices: v0 = 0, v_k = v_{k−1} + e_{perm[k−1]}.
    int verts[4];
    verts[0] = 0;
    for (int k = 1; k <= dim; ++k) verts[k] = verts[k - 1] | (1 << perm[k - 1]);
    // J columns: v_k − v0 scaled by h; gradients of λ_1..λ_d are the rows of J⁻¹.
    // Here v_k − v_{k−1} = h e_{perm[k−1]}, so J = h·(lower-triangular ones
    // in permuted coordinates) and its inverse is explicit:
    // ∇λ_k = (e_{perm[k−1]} − e_{perm[k]}) / h for k < d, ∇λ_d = e_{perm[d−1]} / h.
    double grad[4][3] = {{0}};
    for (int k = 1; k <= dim; ++k) {
      grad[k][perm[k - 1]] += 1.0 / h;
      if (k < dim) grad[k][perm[k]] -= 1.0 / h;
    }
    for (int a = 0; a < dim; ++a) {
      grad[0][a] = 0.0;
      for (int k = 1; k <= dim; ++k) grad[0][a] -= grad[k][a];
    }
    const double vol = std::pow(h, dim) / fact;
    for (int i = 0; i <= dim; ++i)
      for (int j = 0; j <= dim; ++j) {
        const int vi = verts[i], vj = verts[j];
        structural[vi * nv + vj] = 1;
        double gg = 0.0;
        for (int a = 0; a < dim; ++a) gg += grad[i][a] * grad[j][a];
        if (pde == Pde::laplace) {
          K[static_cast<size_t>(vi) * m + vj] += vol * gg;
        } else {
          for (int a = 0; a < dim; ++a)
            for (int b = 0; b < dim; ++b) {
              const double v =
                  lambda * grad[i][a] * grad[j][b] + mu * grad[i][b] * grad[j][a] + (a == b ? mu * gg : 0.0);
              K[static_cast<size_t>(vi * bs + a) * m + vj * bs + b] += vol * v;
            }
        }
      }
  } while (std::next_permutation(perm.begin(), perm.begin() + dim));
  return K;
}

/// Stiffness matrix without boundary conditions (node-major dofs).
inline Matrix assemble(const Grid& g, Pde pde, double lambda = 1.0, double mu = 1.0) {
  const int dim = g.dim, n = g.n, nv = 1 << dim, bs = block_size(pde, dim), m = nv * bs;
  std::vector<char> S;
  const std::vector<double> K = cube_matrix(dim, pde, g.h(), lambda, mu, S);
  int n_off = 1;
  for (int a = 0; a < dim; ++a) n_off *= 3;
  const long N = g.nodes();
  std::vector<int> outer(static_cast<size_t>(N) * bs + 1, 0);
  std::vector<int> inner;
  std::vector<double> values;
  inner.reserve(static_cast<size_t>(N) * bs * bs * (dim == 3 ? 15 : 7));
  values.reserve(inner.capacity());
  std::vector<double> stencil(static_cast<size_t>(n_off) * bs * bs);
  std::vector<char> touched(n_off);
  for (long p = 0; p < N; ++p) {
    const auto c = g.coords(p);
    std::fill(stencil.begin(), stencil.end(), 0.0);
    std::fill(touched.begin(), touched.end(), 0);
    for (int s = 0; s < nv; ++s) {
      bool inside = true;
      for (int a = 0; a < dim; ++a) {
        const int o = c[a] - ((s >> a) & 1);
        if (o < 0 || o > n - 2) inside = false;
      }
      if (!inside) continue;
      for (int t = 0; t < nv; ++t) {
        if (!S[s * nv + t]) continue;
        int off = 0;
        for (int a = dim - 1; a >= 0; --a) off = off * 3 + (((t >> a) & 1) - ((s >> a) & 1) + 1);
        touched[off] = 1;
        for (int i = 0; i < bs; ++i)
          for (int j = 0; j < bs; ++j)
            stencil[(static_cast<size_t>(off) * bs + i) * bs + j] +=
                K[static_cast<size_t>(s * bs + i) * m + t * bs + j];
      }
    }
    for (int i = 0; i < bs; ++i) {
      // Offsets in lexicographic order (last coordinate most significant) give sorted columns.
      for (int off = 0; off < n_off; ++off) {
        if (!touched[off]) continue;
        long q = p, stride = 1;
        for (int a = 0, o = off; a < dim; ++a, o /= 3) {
          q += (o % 3 - 1) * stride;
          stride *= n;
        }
        for (int j = 0; j < bs; ++j) {
          inner.push_back(static_cast<int>(q * bs + j));
          values.push_back(stencil[(static_cast<size_t>(off) * bs + i) * bs + j]);
        }
      }
      outer[p * bs + i + 1] = static_cast<int>(inner.size());
    }
  }
  Matrix A(N * bs, N * bs);
  A.resizeNonZeros(static_cast<long>(inner.size()));
  std::copy(outer.begin(), outer.end(), A.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), A.innerIndexPtr());
  std::copy(values.begin(), values.end(), A.valuePtr());
  return A;
}

/// Node-level P1 prolongation from the grid with n_coarse nodes per direction
/// to the one with 2·n_coarse − 1.
inline Matrix prolongation_nodes(int dim, int n_coarse) {
  const Grid gc{dim, n_coarse}, gf{dim, 2 * n_coarse - 1};
  const long nf = gf.nodes();
  Matrix P(nf, gc.nodes());
  std::vector<int> outer(nf + 1, 0), inner;
  std::vector<double> values;
  for (long f = 0; f < nf; ++f) {
    const auto c = gf.coords(f);
    std::array<int, 3> base{0, 0, 0}, up{0, 0, 0};
    bool odd = false;
    for (int a = 0; a < dim; ++a) {
      base[a] = c[a] / 2;
      up[a] = base[a] + c[a] % 2;
      odd = odd || (c[a] % 2);
    }
    if (!odd) {
      inner.push_back(static_cast<int>(gc.index(base)));
      values.push_back(1.0);
    } else {
      inner.push_back(static_cast<int>(gc.index(base)));
      values.push_back(0.5);
      inner.push_back(static_cast<int>(gc.index(up)));
      values.push_back(0.5);
    }
    outer[f + 1] = static_cast<int>(inner.size());
  }
  P.resizeNonZeros(static_cast<long>(inner.size()));
  std::copy(outer.begin(), outer.end(), P.outerIndexPtr());
  std::copy(inner.begin(), inner.end(), P.innerIndexPtr());
  std::copy(values.begin(), values.end(), P.valuePtr());
  return P;
}

/// Dof-level prolongations P_1..P_L for a hierarchy whose coarsest grid has
/// n0 nodes per direction; the finest has 2^L (n0 − 1) + 1.
inline std::vector<Matrix> prolongations(int dim, int n0, int L, int bs) {
  std::vector<Matrix> P;
  int n = n0;
  for (int l = 1; l <= L; ++l) {
    P.push_back(expand_blocks(prolongation_nodes(dim, n), bs));
    n = 2 * n - 1;
  }
  return P;
}

inline int fine_n(int n0, int L) { return (n0 - 1) * (1 << L) + 1; }

/// Dofs of all nodes for which on_boundary(coords) holds.
inline DofMask node_mask(const Grid& g, int bs, const std::function<bool(const std::array<int, 3>&)>& pred) {
  DofMask m(static_cast<size_t>(g.nodes()) * bs, 0);
  for (long p = 0; p < g.nodes(); ++p)
    if (pred(g.coords(p)))
      for (int a = 0; a < bs; ++a) m[p * bs + a] = 1;
  return m;
}

inline DofMask whole_boundary(const Grid& g, int bs) {
  return node_mask(g, bs, [&](const std::array<int, 3>& c) {
    for (int a = 0; a < g.dim; ++a)
      if (c[a] == 0 || c[a] == g.n - 1) return true;
    return false;
  });
}

/// The face x = 0 (clamped elastic body).
inline DofMask face_x0(const Grid& g, int bs) {
  return node_mask(g, bs, [](const std::array<int, 3>& c) { return c[0] == 0; });
}

/// A Dirichlet problem: matrix with identity rows/columns at the masked dofs.
struct LinearProblem {
  Grid grid;
  int bs = 1;
  Matrix A;
  DofMask fixed;
  std::vector<Matrix> P;
};

inline LinearProblem make_problem(int dim, Pde pde, int n0, int L, bool clamp_face_only = false) {
  LinearProblem p;
  p.grid = Grid{dim, fine_n(n0, L)};
  p.bs = block_size(pde, dim);
  p.fixed = clamp_face_only ? face_x0(p.grid, p.bs) : whole_boundary(p.grid, p.bs);
  p.A = identity_rows_cols(assemble(p.grid, pde), p.fixed);
  p.P = prolongations(dim, n0, L, p.bs);
  return p;
}

/// Deterministic pseudo-random vector in [−1, 1] (no <random> state across tests).
inline Vector random_vector(long n, unsigned seed = 1) {
  Vector v(n);
  unsigned long s = seed * 2654435761ul + 12345;
  for (long i = 0; i < n; ++i) {
    s = s * 6364136223846793005ul + 1442695040888963407ul;
    v[i] = static_cast<double>((s >> 11) & ((1ul << 52) - 1)) / static_cast<double>(1ul << 51) - 1.0;
  }
  return v;
}

inline void zero_masked(Vector& v, const DofMask& m) {
  for (long i = 0; i < v.size(); ++i)
    if (m[i]) v[i] = 0.0;
}

}  // namespace cmg::solver::testing
