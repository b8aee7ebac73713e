// CHOLMOD wrapper: accuracy (simplicial and supernodal), failure reporting.
#include <gtest/gtest.h>

#include <Eigen/Dense>

#include "solver/direct_solver.hh"
#include "test_solver_problems.hh"

namespace cmg::solver {
namespace {

using namespace testing;

using Mode = DirectSolverOptions::Mode;

TEST(DirectSolver, SolvesSimplicialAndSupernodal) {
  for (const Mode mode : {Mode::automatic, Mode::simplicial, Mode::supernodal})
    for (int n : {9, 25}) {  // 3D Laplace: 729 and 15625 dofs
      const Grid g{3, n};
      const DofMask fixed = whole_boundary(g, 1);
      const Matrix A = identity_rows_cols(assemble(g, Pde::laplace), fixed);
      DirectSolver solver({.mode = mode});
      ASSERT_TRUE(solver.compute(A)) << solver.error();
      const Vector b = random_vector(A.rows(), 3);
      Vector x;
      solver.solve(b, x);
      EXPECT_LT((A * x - b).norm(), 1e-10 * b.norm()) << n;
      // Refactorisation with new values on the same pattern.
      Matrix B = A;
      for (long k = 0; k < B.nonZeros(); ++k) B.valuePtr()[k] *= 2.0;
      ASSERT_TRUE(solver.factorize(B)) << solver.error();
      solver.solve(b, x);
      EXPECT_LT((B * x - b).norm(), 1e-10 * b.norm());
    }
}

// Every mode refuses indefinite and singular matrices (the automatic and
// simplicial LDLᵀ factors of CHOLMOD report them through the pivot check).
TEST(DirectSolver, ReportsIndefiniteAndSingularMatrices) {
  for (const Mode mode : {Mode::automatic, Mode::simplicial, Mode::supernodal}) {
    Eigen::MatrixXd D = Eigen::MatrixXd::Identity(3, 3);
    D(1, 1) = -1.0;
    Matrix A = D.sparseView();
    A.makeCompressed();
    DirectSolver solver({.mode = mode});
    EXPECT_FALSE(solver.compute(A));
    EXPECT_NE(solver.error().find("not positive definite"), std::string::npos) << solver.error();
    Vector x;
    EXPECT_THROW(solver.solve(Vector::Ones(3), x), std::logic_error);

    // Pure Neumann Laplacian: positive semidefinite, singular.
    const Matrix N = assemble(Grid{2, 17}, Pde::laplace);
    EXPECT_FALSE(solver.compute(N));
    EXPECT_FALSE(solver.error().empty());

    // Pattern mismatch.
    const Matrix S = identity_rows_cols(N, whole_boundary(Grid{2, 17}, 1));
    ASSERT_TRUE(solver.compute(S)) << solver.error();
    EXPECT_FALSE(solver.factorize(N));
    EXPECT_NE(solver.error().find("pattern"), std::string::npos);
  }
}

}  // namespace
}  // namespace cmg::solver
