// Galerkin triple product: agreement with Eigen, pattern reuse, row updates
// under truncation, block expansion and row truncation.
#include <gtest/gtest.h>

#include "solver/block_structure.hh"
#include "solver/galerkin.hh"
#include "test_solver_problems.hh"

namespace cmg::solver {
namespace {

using namespace testing;

double max_abs(const Matrix& M) {
  double m = 0.0;
  for (long k = 0; k < M.nonZeros(); ++k) m = std::max(m, std::abs(M.valuePtr()[k]));
  return m;
}

double max_diff(const Matrix& X, const Matrix& Y) {
  const Matrix D = X - Y;
  return max_abs(D);
}

Matrix eigen_galerkin(const Matrix& P, const Matrix& A) {
  Matrix C = Matrix(P.transpose()) * A * P;
  C.makeCompressed();
  return C;
}

TEST(BlockStructure, ExpandBlocksIsKroneckerWithIdentity) {
  const Matrix Pn = prolongation_nodes(2, 3);
  const Matrix P = expand_blocks(Pn, 2);
  ASSERT_EQ(P.rows(), 2 * Pn.rows());
  ASSERT_EQ(P.cols(), 2 * Pn.cols());
  EXPECT_EQ(P.nonZeros(), 2 * Pn.nonZeros());
  for (int i = 0; i < Pn.rows(); ++i)
    for (int j = 0; j < Pn.cols(); ++j)
      for (int a = 0; a < 2; ++a)
        for (int b = 0; b < 2; ++b) ASSERT_EQ(P.coeff(2 * i + a, 2 * j + b), a == b ? Pn.coeff(i, j) : 0.0);
}

TEST(BlockStructure, TruncateRowsRemovesRowsFromPattern) {
  const Matrix P = expand_blocks(prolongation_nodes(2, 3), 2);
  DofMask mask(P.rows(), 0);
  for (long i = 0; i < P.rows(); i += 3) mask[i] = 1;
  const Matrix T = truncate_rows(P, mask);
  long expected = 0;
  for (int i = 0; i < P.rows(); ++i) {
    const int nnz = T.outerIndexPtr()[i + 1] - T.outerIndexPtr()[i];
    if (mask[i]) {
      EXPECT_EQ(nnz, 0);
    } else {
      EXPECT_EQ(nnz, P.outerIndexPtr()[i + 1] - P.outerIndexPtr()[i]);
      for (int j = 0; j < P.cols(); ++j) ASSERT_EQ(T.coeff(i, j), P.coeff(i, j));
    }
    expected += nnz;
  }
  EXPECT_EQ(T.nonZeros(), expected);
}

TEST(Galerkin, AgreesWithEigenLaplace) {
  for (int dim : {1, 2, 3}) {
    const Grid g{dim, dim == 3 ? 9 : 17};
    const Matrix A = assemble(g, Pde::laplace);
    const Matrix P = prolongation_nodes(dim, (g.n + 1) / 2);
    const Matrix C = galerkin_product(P, A);
    EXPECT_LE(max_diff(C, eigen_galerkin(P, A)), 1e-13 * max_abs(C)) << "dim " << dim;
  }
}

TEST(Galerkin, AgreesWithEigenElasticity) {
  for (int dim : {2, 3}) {
    const Grid g{dim, dim == 3 ? 9 : 17};
    const Matrix A = assemble(g, Pde::elasticity, 2.0, 1.0);
    const Matrix P = expand_blocks(prolongation_nodes(dim, (g.n + 1) / 2), dim);
    const Matrix C = galerkin_product(P, A);
    const Matrix E = eigen_galerkin(P, A);
    EXPECT_LE(max_diff(C, E), 1e-13 * max_abs(C)) << "dim " << dim;
    // Symmetric, diagonal present in every row.
    EXPECT_LE(max_diff(C, Matrix(C.transpose())), 1e-13 * max_abs(C));
    for (int I = 0; I < C.rows(); ++I) EXPECT_GT(C.coeff(I, I), 0.0);
  }
}

TEST(Galerkin, RandomRectangularProlongation) {
  const Grid g{2, 9};
  const Matrix A = assemble(g, Pde::laplace);
  const long nf = A.rows(), nc = 20;
  std::vector<Eigen::Triplet<double>> t;
  const Vector r = random_vector(nf * 3, 11);
  for (long i = 0; i < nf; ++i)
    for (int k = 0; k < 3; ++k) t.emplace_back(i, static_cast<int>((r[3 * i + k] + 1) * 0.5 * (nc - 1)), r[3 * i + k]);
  Matrix P(nf, nc);
  P.setFromTriplets(t.begin(), t.end());
  const Matrix C = galerkin_product(P, A);
  EXPECT_LE(max_diff(C, eigen_galerkin(P, A)), 1e-13 * max_abs(C));
}

TEST(Galerkin, UpdateKeepsPatternAndRecomputesValues) {
  const Grid g{2, 17};
  Matrix A = assemble(g, Pde::elasticity);
  const Matrix P = expand_blocks(prolongation_nodes(2, 9), 2);
  GalerkinProduct gp(P, A);
  const long nnz = gp.result().nonZeros();
  for (long k = 0; k < A.nonZeros(); ++k) A.valuePtr()[k] *= 1.0 + 0.1 * std::sin(k);
  gp.update(A);
  EXPECT_EQ(gp.result().nonZeros(), nnz);
  EXPECT_LE(max_diff(gp.result(), eigen_galerkin(P, A)), 1e-13 * max_abs(gp.result()));
}

TEST(Galerkin, UpdateRowsUnderTruncationAgreesWithFullRecompute) {
  const Grid g{2, 33};
  const Matrix A = assemble(g, Pde::elasticity);
  const Matrix P = expand_blocks(prolongation_nodes(2, 17), 2);
  GalerkinProduct gp(P, A);
  // Truncate the normal dofs of a strip of fine nodes (a contact zone).
  DofMask mask(A.rows(), 0);
  std::vector<int> changed;
  for (long node = 0; node < g.nodes(); ++node) {
    const auto c = g.coords(node);
    if (c[1] == 0 && c[0] > 5 && c[0] < 20) {
      mask[2 * node + 1] = 1;
      changed.push_back(static_cast<int>(2 * node + 1));
    }
  }
  // Dirty coarse rows: coarse support of the A-neighbourhood of the changed dofs.
  std::vector<char> near(A.rows(), 0), dirty_mark(P.cols(), 0);
  for (int m : changed)
    for (int k = A.outerIndexPtr()[m]; k < A.outerIndexPtr()[m + 1]; ++k) near[A.innerIndexPtr()[k]] = 1;
  std::vector<int> dirty;
  for (int j = 0; j < A.rows(); ++j)
    if (near[j])
      for (int k = P.outerIndexPtr()[j]; k < P.outerIndexPtr()[j + 1]; ++k)
        if (!dirty_mark[P.innerIndexPtr()[k]]) {
          dirty_mark[P.innerIndexPtr()[k]] = 1;
          dirty.push_back(P.innerIndexPtr()[k]);
        }
  gp.set_row_mask(&mask);
  gp.update_rows(A, dirty);
  const Matrix reference = eigen_galerkin(truncate_rows(P, mask), A);
  EXPECT_LE(max_diff(gp.result(), reference), 1e-13 * max_abs(reference));
  EXPECT_LT(dirty.size(), static_cast<size_t>(P.cols() / 4));
  // Untruncating again restores the original product.
  gp.set_row_mask(nullptr);
  gp.update_rows(A, dirty);
  EXPECT_LE(max_diff(gp.result(), eigen_galerkin(P, A)), 1e-13 * max_abs(reference));
}

TEST(Galerkin, RejectsMismatchedSizes) {
  const Matrix A = assemble(Grid{2, 5}, Pde::laplace);
  const Matrix P = prolongation_nodes(2, 2);  // 9 fine rows, A has 25
  EXPECT_THROW(galerkin_product(P, A), std::invalid_argument);
  GalerkinProduct gp(prolongation_nodes(2, 3), A);
  const Matrix B = assemble(Grid{2, 5}, Pde::elasticity);
  EXPECT_THROW(gp.update(B), std::invalid_argument);
}

}  // namespace
}  // namespace cmg::solver
