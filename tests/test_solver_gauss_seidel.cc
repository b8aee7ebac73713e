// Block Gauss-Seidel sweep kernel: hand computations, energy decrease, fixed dofs.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <cmath>
#include <initializer_list>
#include <vector>

#include "solver/gauss_seidel.hh"
#include "solver/operator.hh"
#include "test_solver_problems.hh"

namespace cmg::solver {
namespace {

Matrix from_dense(const Eigen::MatrixXd& D) {
  Matrix A = D.sparseView();
  A.makeCompressed();
  return A;
}

double energy(const Matrix& A, const Vector& b, const Vector& x) { return 0.5 * x.dot(A * x) - b.dot(x); }

TEST(GaussSeidel, ScalarForwardSweepMatchesHandComputation) {
  Eigen::MatrixXd D(3, 3);
  D << 4, -1, 0, -1, 4, -1, 0, -1, 4;
  const Matrix A = from_dense(D);
  const Vector b = Vector::Constant(3, 1.0);
  Vector x = Vector::Zero(3);
  const BlockDiagonal inv(A, 1);
  block_gauss_seidel_sweep<1>(A, b, x, inv, nullptr, SweepDirection::forward);
  // x0 = 1/4; x1 = (1 + 1/4)/4 = 5/16; x2 = (1 + 5/16)/4 = 21/64.
  EXPECT_DOUBLE_EQ(x[0], 0.25);
  EXPECT_DOUBLE_EQ(x[1], 5.0 / 16.0);
  EXPECT_DOUBLE_EQ(x[2], 21.0 / 64.0);
  // Backward from zero: x2 = 1/4, x1 = 5/16, x0 = 21/64.
  x.setZero();
  block_gauss_seidel_sweep(1, A, b, x, inv, nullptr, SweepDirection::backward);
  EXPECT_DOUBLE_EQ(x[2], 0.25);
  EXPECT_DOUBLE_EQ(x[1], 5.0 / 16.0);
  EXPECT_DOUBLE_EQ(x[0], 21.0 / 64.0);
}

TEST(GaussSeidel, BlockSweepSolvesEachBlockExactly) {
  // 4x4 SPD with two 2x2 blocks: a block GS sweep from x = 0 equals
  // x_0 = A00⁻¹ b_0, x_1 = A11⁻¹ (b_1 − A10 x_0).
  Eigen::MatrixXd D(4, 4);
  D << 5, 1, -1, 0.5, 1, 4, 0.2, -1, -1, 0.2, 6, 1.5, 0.5, -1, 1.5, 3;
  const Matrix A = from_dense(D);
  Vector b(4);
  b << 1, -2, 3, 0.5;
  Vector x = Vector::Zero(4);
  const BlockDiagonal inv(A, 2);
  block_gauss_seidel_sweep<2>(A, b, x, inv, nullptr, SweepDirection::forward);
  const Eigen::Vector2d x0 = D.block(0, 0, 2, 2).ldlt().solve(b.head(2));
  const Eigen::Vector2d x1 = D.block(2, 2, 2, 2).ldlt().solve(b.tail(2) - D.block(2, 0, 2, 2) * x0);
  EXPECT_NEAR((x.head(2) - x0).norm(), 0.0, 1e-15);
  EXPECT_NEAR((x.tail(2) - x1).norm(), 0.0, 1e-15);
}

TEST(GaussSeidel, FixedDofsAreUntouchedAndActLikeOffDiagonalTerms) {
  Eigen::MatrixXd D(4, 4);
  D << 5, 1, -1, 0.5, 1, 4, 0.2, -1, -1, 0.2, 6, 1.5, 0.5, -1, 1.5, 3;
  const Matrix A = from_dense(D);
  Vector b(4);
  b << 1, -2, 3, 0.5;
  DofMask fixed{0, 1, 0, 0};  // second dof of the first block fixed
  Vector x(4);
  x << 0, 0.7, 0, 0;
  const BlockDiagonal inv(A, 2, &fixed);
  block_gauss_seidel_sweep<2>(A, b, x, inv, &fixed, SweepDirection::forward);
  EXPECT_EQ(x[1], 0.7);
  // First block: only dof 0 free, x0 = (b0 − A01·0.7) / A00.
  EXPECT_NEAR(x[0], (1.0 - 1.0 * 0.7) / 5.0, 1e-15);
  const Eigen::Vector2d x1 = D.block(2, 2, 2, 2).ldlt().solve(b.tail(2) - D.block(2, 0, 2, 2) * x.head(2));
  EXPECT_NEAR((x.tail(2) - x1).norm(), 0.0, 1e-15);
}

TEST(GaussSeidel, SymmetricSweepDecreasesEnergyAndKeepsFixedDofs) {
  using namespace testing;
  for (int dim : {2, 3}) {
    const auto p = make_problem(dim, Pde::elasticity, 3, dim == 2 ? 3 : 2, true);
    const Vector b = random_vector(p.A.rows(), 3);
    Vector x = random_vector(p.A.rows(), 4);
    const Vector x0 = x;
    const BlockDiagonal inv(p.A, p.bs, &p.fixed);
    double J = energy(p.A, b, x);
    for (int s = 0; s < 10; ++s) {
      block_gauss_seidel_sweep(p.bs, p.A, b, x, inv, &p.fixed, SweepDirection::symmetric);
      const double Jn = energy(p.A, b, x);
      EXPECT_LT(Jn, J) << "dim " << dim << " sweep " << s;
      J = Jn;
    }
    for (long i = 0; i < x.size(); ++i) {
      if (p.fixed[i]) {
        ASSERT_EQ(x[i], x0[i]);
      }
    }
  }
}

TEST(GaussSeidel, ConvergesToSolution) {
  using namespace testing;
  const auto p = make_problem(2, Pde::laplace, 3, 2);  // 9x9 grid
  const Vector b = random_vector(p.A.rows(), 7);
  Vector x = Vector::Zero(p.A.rows());
  const BlockDiagonal inv(p.A, 1);
  for (int s = 0; s < 500; ++s) block_gauss_seidel_sweep<1>(p.A, b, x, inv, nullptr, SweepDirection::symmetric);
  Vector Ax;
  multiply(p.A, x, Ax);
  EXPECT_LT((Ax - b).norm(), 1e-10 * b.norm());
}

// The matvec and the sweeps multiply the rows of a node in one pass when
// they share their column list, and must notice when they only look alike.
// 12 dofs, 4 nodes of 3, dense symmetric diagonal blocks: node 0's rows
// share their columns, node 1 has an identity row (a fixed dof), node 2's
// rows have the same length and end columns but another column in the
// middle; rows 9 and 10 share theirs (a 2-row group in an 11-row matrix).
Matrix nearly_blocked_matrix(int n) {
  Eigen::MatrixXd D = Eigen::MatrixXd::Zero(n, n);
  const auto set = [&](int i, std::initializer_list<int> cols) {
    for (const int j : cols)
      if (j < n) D(i, j) = i == j ? 10.0 : 0.1 * (1 + (i + j) % 5);
  };
  for (const int i : {0, 1, 2}) set(i, {0, 1, 2, 4, 9});
  set(3, {3});
  set(4, {0, 4, 5, 10});
  set(5, {4, 5, 10});
  set(6, {1, 3, 6, 7, 8, 10});
  set(7, {1, 4, 6, 7, 8, 10});
  set(8, {1, 5, 6, 7, 8, 10});
  for (const int i : {9, 10}) set(i, {0, 9, 10});
  if (n > 11) set(11, {11});
  return from_dense(D);
}

TEST(GaussSeidel, RowsOfANodeMultipliedTogetherOnlyWhereTheyShareColumns) {
  // Rows reordered so that the product meets each case before a failed
  // group makes it take the following rows one by one: a 2-row group, a
  // 3-row group, rows that only look alike.
  const Eigen::MatrixXd D = nearly_blocked_matrix(11).toDense();
  const std::vector<int> order{9, 10, 0, 1, 2, 6, 7, 8, 3, 4, 5};
  Eigen::MatrixXd R(11, 11);
  for (int k = 0; k < 11; ++k) R.row(k) = D.row(order[k]);
  const Matrix A = from_dense(R);
  Vector x(11);
  for (int i = 0; i < 11; ++i) x[i] = std::sin(1.0 + 3.0 * i);
  Vector y;
  multiply(A, x, y);
  const Vector expected = R * x;
  EXPECT_LT((y - expected).lpNorm<Eigen::Infinity>(), 1e-14);
}

TEST(GaussSeidel, SweepOverNodesThatOnlyLookBlockedMatchesTheDenseSweep) {
  const Matrix A = nearly_blocked_matrix(12);
  const Eigen::MatrixXd D = A.toDense();
  Vector b(12);
  for (int i = 0; i < 12; ++i) b[i] = std::cos(2.0 * i);
  Vector x = Vector::Zero(12);
  const BlockDiagonal inv(A, 3);
  block_gauss_seidel_sweep<3>(A, b, x, inv, nullptr, SweepDirection::forward);
  Vector ref = Vector::Zero(12);
  for (int node = 0; node < 4; ++node) {
    const Eigen::Vector3d r = b.segment<3>(3 * node) - D.middleRows(3 * node, 3) * ref;
    ref.segment<3>(3 * node) += D.block(3 * node, 3 * node, 3, 3).ldlt().solve(r);
  }
  EXPECT_LT((x - ref).lpNorm<Eigen::Infinity>(), 1e-14);
}

TEST(GaussSeidel, BadInputThrows) {
  Eigen::MatrixXd D(2, 2);
  D << 1, 2, 2, 1;  // indefinite block
  const Matrix A = from_dense(D);
  EXPECT_THROW(BlockDiagonal(A, 2), std::runtime_error);
  const BlockDiagonal scalar(A, 1);  // 1x1 blocks are fine
  Vector x = Vector::Zero(2);
  EXPECT_THROW(block_gauss_seidel_sweep(4, A, Vector::Zero(2), x, scalar, nullptr, SweepDirection::forward),
               std::invalid_argument);
}

}  // namespace
}  // namespace cmg::solver
