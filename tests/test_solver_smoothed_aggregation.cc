// Smoothed aggregation (solver/smoothed_aggregation.hh) and the algebraic
// levels the Galerkin hierarchy adds below a large coarsest level: the
// prolongation keeps the near-null space, pads 2D elasticity to whole
// blocks, gives multigrid rates from a single level, and TNNMG on a contact
// problem converges to the same solution as with the exact coarse solve.
#include <gtest/gtest.h>

#include <cstdio>
#include <memory>

#include "solver/box_loop.hh"
#include "solver/linear_multigrid.hh"
#include "solver/loop_solver.hh"
#include "solver/smoothed_aggregation.hh"
#include "solver/tnnmg.hh"
#include "test_solver_obstacle.hh"
#include "test_solver_rates.hh"

namespace cmg::solver {
namespace {

using namespace testing;

// Constants (bs = 1) or the rigid-body modes of the grid's nodes.
Eigen::MatrixXd near_null(const Grid& g, int bs) {
  const int k = bs == 1 ? 1 : (g.dim == 2 ? 3 : 6);
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(g.nodes() * bs, k);
  for (long p = 0; p < g.nodes(); ++p) {
    const auto c = g.coords(p);
    const double x = c[0] * g.h() - 0.5, y = c[1] * g.h() - 0.5, z = g.dim == 3 ? c[2] * g.h() - 0.5 : 0.0;
    if (bs == 1) {
      B(p, 0) = 1.0;
      continue;
    }
    for (int a = 0; a < bs; ++a) B(p * bs + a, a) = 1.0;
    if (g.dim == 2) {
      B(p * 2, 2) = -y;
      B(p * 2 + 1, 2) = x;
    } else {  // rotations about z, x, y
      B(p * 3, 3) = -y, B(p * 3 + 1, 3) = x;
      B(p * 3 + 1, 4) = -z, B(p * 3 + 2, 4) = y;
      B(p * 3 + 2, 5) = -x, B(p * 3, 5) = z;
    }
  }
  return B;
}

TEST(SmoothedAggregation, KeepsTheNearNullSpaceAwayFromTheBoundary) {
  const Grid g{3, 9};
  const int bs = 3;
  const DofMask fixed = whole_boundary(g, bs);
  const Matrix K = assemble(g, Pde::elasticity);  // pure Neumann: K B = 0
  const Eigen::MatrixXd B = near_null(g, bs);
  ASSERT_LT((K * B).cwiseAbs().maxCoeff(), 1e-10);
  const AggregationLevel level = smoothed_aggregation(identity_rows_cols(K, fixed), bs, B, fixed);
  const Matrix& P = level.prolongation;
  ASSERT_EQ(P.rows(), K.rows());
  EXPECT_EQ(P.cols(), 6L * level.aggregates);
  EXPECT_LT(P.cols(), K.rows() / 4);  // 343 free nodes into aggregates of ~ a node and its neighbours
  const Eigen::MatrixXd PB = P * level.near_null;
  const Matrix A = identity_rows_cols(K, fixed);
  long checked = 0;
  for (long i = 0; i < A.rows(); ++i) {
    if (fixed[i]) {
      for (Matrix::InnerIterator it(P, i); it; ++it) EXPECT_EQ(it.value(), 0.0) << "fixed row " << i;
      continue;
    }
    // Rows whose A-row sees no fixed dof: P B_c = B there (the Jacobi step
    // subtracts ω D⁻¹ A B = 0 from the tentative P_t B_c = B).
    bool interior = true;
    for (Matrix::InnerIterator it(K, i); it; ++it) interior = interior && !fixed[it.col()];
    if (!interior) continue;
    ++checked;
    EXPECT_LT((PB.row(i) - B.row(i)).cwiseAbs().maxCoeff(), 1e-10) << "row " << i;
  }
  EXPECT_EQ(checked, 375);  // the 5³ nodes two layers inside
}

TEST(SmoothedAggregation, PadsTwoDimensionalElasticityToWholeBlocks) {
  const Grid g{2, 17};
  const DofMask fixed = face_x0(g, 2);
  const Matrix A = identity_rows_cols(assemble(g, Pde::elasticity), fixed);
  const AggregationLevel level = smoothed_aggregation(A, 2, near_null(g, 2), fixed);
  // Three modes per aggregate, padded to four coarse dofs (two blocks): the
  // fourth column of every aggregate is zero, a dead dof for the hierarchy.
  ASSERT_EQ(level.prolongation.cols(), 4L * level.aggregates);
  const Eigen::VectorXd column_norms = Eigen::MatrixXd(level.prolongation).colwise().norm();
  for (int a = 0; a < level.aggregates; ++a) {
    EXPECT_EQ(column_norms[4 * a + 3], 0.0) << a;
    EXPECT_GT(column_norms[4 * a], 0.0) << a;
  }
}

TEST(SmoothedAggregation, InvalidSizesAreRefused) {
  const Grid g{2, 5};
  const Matrix A = assemble(g, Pde::laplace);
  const DofMask none(A.rows(), 0);
  EXPECT_THROW(smoothed_aggregation(A, 1, Eigen::MatrixXd::Ones(A.rows() - 1, 1), none), std::invalid_argument);
  EXPECT_THROW(smoothed_aggregation(A, 2, Eigen::MatrixXd::Ones(A.rows(), 1), none), std::invalid_argument);
}

// Algebraic levels alone (no mesh levels at all) make a working multigrid
// method: the rates of plain smoothed aggregation with V(2,2) block GS
// (measured 0.23, 0.55, 0.40; unsmoothed aggregation gives 0.77 on the
// Laplacian, θ = 0 gives 0.38 on its two-grid method).
TEST(SmoothedAggregation, MultigridFromASingleLevel) {
  struct Case {
    int dim, n;
    Pde pde;
    double max_rate;
  };
  for (const Case c :
       {Case{2, 65, Pde::laplace, 0.3}, Case{2, 33, Pde::elasticity, 0.65}, Case{3, 13, Pde::elasticity, 0.45}}) {
    const Grid g{c.dim, c.n};
    const int bs = block_size(c.pde, c.dim);
    const DofMask fixed = face_x0(g, bs);
    const Matrix A = identity_rows_cols(assemble(g, c.pde), fixed);
    MultigridOptions o;
    o.block_size = bs;
    o.algebraic.max_coarsest_dofs = 100;
    o.algebraic.near_null = std::make_shared<const Eigen::MatrixXd>(near_null(g, bs));
    LinearMultigrid mg(A, fixed, {}, o);
    const double rate = cycle_contraction_rate(mg, A, fixed, 25, 7, 1e-13);
    std::printf("SA V(2,2), %dD %s, %ld dofs: %d algebraic levels, coarsest %ld dofs, rate %.3f\n", c.dim,
                c.pde == Pde::laplace ? "Laplace" : "elasticity", static_cast<long>(A.rows()),
                mg.hierarchy().algebraic_levels(), static_cast<long>(mg.hierarchy().matrix(0).rows()), rate);
    EXPECT_GE(mg.hierarchy().algebraic_levels(), 2);
    EXPECT_LE(mg.hierarchy().matrix(0).rows(), 100);
    EXPECT_LE(rate, c.max_rate);
  }
}

// Below the mesh levels of a 3D contact problem: TNNMG reaches the solution
// of the exact coarse solve, at a rate close to it.
TEST(SmoothedAggregation, TnnmgBelowTheMeshLevelsAgreesWithTheExactCoarseSolve) {
  const int n0 = 5;
  const auto t = contact_problem(3, n0, 2, 0.1);
  const BoxConstrainedProblem p = t.problem();
  Vector solution[2];
  double rate[2];
  for (int algebraic = 0; algebraic < 2; ++algebraic) {
    TnnmgOptions o;
    o.linear.pre_smoothing = o.linear.post_smoothing = 2;
    if (algebraic) {
      o.linear.algebraic.max_coarsest_dofs = 100;  // the coarsest mesh level has 375 dofs
      o.linear.algebraic.near_null = std::make_shared<const Eigen::MatrixXd>(near_null(Grid{3, n0}, 3));
    }
    TNNMG tn(p, t.P, o);
    EXPECT_EQ(tn.multigrid().hierarchy().algebraic_levels(), algebraic);
    Vector x = Vector::Zero(p.size());
    BoxLoopOptions bo;
    bo.loop.max_iterations = 60;
    bo.loop.tolerance = 1e-13;
    const BoxSolveResult r = solve_box_loop(tn, p, x, bo);
    EXPECT_TRUE(r.converged) << r.reason;
    EXPECT_EQ(r.energy_increases, 0);
    EXPECT_GT(r.history.back().active, 10);
    solution[algebraic] = x;
    rate[algebraic] = r.rate;
    std::printf("TNNMG %s: %d iterations, rate %.3f\n", algebraic ? "with algebraic levels" : "exact coarse solve",
                r.iterations, r.rate);
  }
  EXPECT_LT((solution[1] - solution[0]).cwiseAbs().maxCoeff(), 1e-9 * solution[0].cwiseAbs().maxCoeff());
  EXPECT_LE(rate[1], 1.5 * rate[0] + 0.05);
}

}  // namespace
}  // namespace cmg::solver
