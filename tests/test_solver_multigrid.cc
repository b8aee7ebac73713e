// Linear multigrid: V/W-cycle rates (level independence), CG preconditioning,
// elasticity with block smoothing, truncation updates, singular coarse grids,
// coarse dofs removed by zero prolongation columns.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>

#include "solver/block_structure.hh"
#include "solver/cg.hh"
#include "solver/linear_multigrid.hh"
#include "solver/loop_solver.hh"
#include "test_solver_problems.hh"
#include "test_solver_rates.hh"

namespace cmg::solver {
namespace {

using namespace testing;

// Asymptotic energy-norm contraction of the error for A x = 0 from a random start.
double measure_rate(LinearMultigrid& mg, const LinearProblem& p, int cycles = 20) {
  return cycle_contraction_rate(mg, p.A, p.fixed, cycles, 5, 1e-12);
}

TEST(LinearMultigrid, VCycleRate2dLaplaceIsSmallAndLevelIndependent) {
  std::vector<double> rates;
  for (int L = 2; L <= 6; ++L) {
    const auto p = make_problem(2, Pde::laplace, 3, L);
    LinearMultigrid mg(p.A, p.fixed, p.P, {});
    rates.push_back(measure_rate(mg, p));
    std::printf("2D Laplace V(2,2): %d levels, %ld dofs, rate %.4f\n", L + 1, static_cast<long>(p.A.rows()),
                rates.back());
    EXPECT_LE(rates.back(), 0.2);
  }
  // Level independence: a slow creep that dies out (the 3-level case is
  // special, its coarse grid has a single dof).
  const auto [lo, hi] = std::minmax_element(rates.begin() + 1, rates.end());
  EXPECT_LT(*hi - *lo, 0.05);
  EXPECT_LT(rates[4] - rates[3], 0.015);
}

TEST(LinearMultigrid, WCycleAndOneDirectionSmoothers) {
  const auto p = make_problem(2, Pde::laplace, 3, 5);
  MultigridOptions w;
  w.cycle_gamma = 2;
  LinearMultigrid mgw(p.A, p.fixed, p.P, w);
  const double rw = measure_rate(mgw, p);
  LinearMultigrid mgv(p.A, p.fixed, p.P, {});
  const double rv = measure_rate(mgv, p);
  MultigridOptions fwd;
  fwd.smoother = SweepDirection::forward;
  LinearMultigrid mgf(p.A, p.fixed, p.P, fwd);
  const double rf = measure_rate(mgf, p);
  std::printf("2D Laplace: V %.4f, W %.4f, V forward-only %.4f\n", rv, rw, rf);
  EXPECT_LE(rw, rv + 1e-3);
  EXPECT_LE(rw, 0.2);
  EXPECT_LE(rf, 0.3);
}

TEST(LinearMultigrid, ThreeDimensionalLaplaceAndOneDimensional) {
  const auto p3 = make_problem(3, Pde::laplace, 3, 3);
  LinearMultigrid mg3(p3.A, p3.fixed, p3.P, {});
  const double r3 = measure_rate(mg3, p3);
  const auto p1 = make_problem(1, Pde::laplace, 3, 7);
  LinearMultigrid mg1(p1.A, p1.fixed, p1.P, {});
  const double r1 = measure_rate(mg1, p1);
  std::printf("3D Laplace V(2,2) rate %.4f, 1D %.4f\n", r3, r1);
  EXPECT_LE(r3, 0.3);
  EXPECT_LE(r1, 0.1);
}

TEST(LinearMultigrid, CgWithMultigridConvergesInFewIterations) {
  for (int L : {3, 5, 7}) {
    const auto p = make_problem(2, Pde::laplace, 3, L);
    LinearMultigrid mg(p.A, p.fixed, p.P, {});
    Vector b = random_vector(p.A.rows(), 2);
    zero_masked(b, p.fixed);
    Vector x = Vector::Zero(p.A.rows());
    const MatrixOperator op(p.A);
    const SolveResult res = pcg(op, b, x, &mg, {});
    std::printf("2D Laplace CG+MG %ld dofs: %d iterations, %s\n", static_cast<long>(p.A.rows()), res.iterations,
                res.reason.c_str());
    EXPECT_TRUE(res.converged);
    EXPECT_LE(res.iterations, 10);
    for (long i = 0; i < x.size(); ++i) {
      if (p.fixed[i]) {
        ASSERT_EQ(x[i], 0.0);
      }
    }
  }
}

TEST(TestProblems, ElasticityKernelIsRigidBodyModes) {
  const Grid g{2, 9};
  const Matrix A = assemble(g, Pde::elasticity, 2.0, 1.0);
  Vector tx(A.rows()), ty(A.rows()), rot(A.rows()), stretch(A.rows());
  for (long node = 0; node < g.nodes(); ++node) {
    const auto c = g.coords(node);
    const double x = c[0] * g.h(), y = c[1] * g.h();
    tx.segment<2>(2 * node) << 1, 0;
    ty.segment<2>(2 * node) << 0, 1;
    rot.segment<2>(2 * node) << -y, x;
    stretch.segment<2>(2 * node) << x, 0;
  }
  EXPECT_LT((A * tx).norm(), 1e-12);
  EXPECT_LT((A * ty).norm(), 1e-12);
  EXPECT_LT((A * rot).norm(), 1e-12);
  EXPECT_GT(stretch.dot(A * stretch), 0.1);
  EXPECT_LT((A - Matrix(A.transpose())).norm(), 1e-12 * A.norm());
}

TEST(LinearMultigrid, ElasticityWithBlockSmoothing) {
  for (int dim : {2, 3}) {
    const auto p = make_problem(dim, Pde::elasticity, 3, dim == 2 ? 5 : 3, true);
    MultigridOptions o;
    o.block_size = dim;
    LinearMultigrid mg(p.A, p.fixed, p.P, o);
    const double rate = measure_rate(mg, p);
    Vector b = random_vector(p.A.rows(), 9);
    zero_masked(b, p.fixed);
    Vector x = Vector::Zero(p.A.rows());
    const MatrixOperator op(p.A);
    const SolveResult res = pcg(op, b, x, &mg, {});
    std::printf("%dD elasticity (%ld dofs, clamped at x=0): V(2,2) rate %.4f, CG+MG %d iterations\n", dim,
                static_cast<long>(p.A.rows()), rate, res.iterations);
    // P1 elasticity (λ = μ) with point-block GS: the V(2,2) rate is about
    // 0.45-0.5 (a W-cycle gives 0.33), bounded over levels.
    EXPECT_LE(rate, 0.6);
    EXPECT_TRUE(res.converged);
    EXPECT_LE(res.iterations, 20);
  }
}

TEST(LinearMultigrid, LoopSolverWithMultigridStep) {
  const auto p = make_problem(2, Pde::laplace, 3, 5);
  LinearMultigrid mg(p.A, p.fixed, p.P, {});
  Vector b = random_vector(p.A.rows(), 4);
  zero_masked(b, p.fixed);
  Vector x = Vector::Zero(p.A.rows());
  LinearMultigridStep step(mg, b);
  LoopOptions o;
  o.tolerance = 1e-10;
  int calls = 0;
  o.on_iteration = [&](const IterationRecord&) { ++calls; };
  const SolveResult res = solve_loop(step, x, EnergyNorm(p.A), o);
  EXPECT_TRUE(res.converged) << res.reason;
  EXPECT_EQ(calls, res.iterations);
  EXPECT_LE(res.iterations, 15);
  EXPECT_LE(res.rate, 0.2);
  EXPECT_LT((p.A * x - b).norm(), 1e-8 * b.norm());
}

TEST(LinearMultigrid, NoProlongationsMeansExactSolve) {
  const auto p = make_problem(2, Pde::laplace, 9, 0);
  LinearMultigrid mg(p.A, p.fixed, {}, {});
  Vector b = random_vector(p.A.rows(), 4);
  zero_masked(b, p.fixed);
  Vector x = Vector::Zero(p.A.rows());
  mg.cycle(b, x);
  EXPECT_LT((p.A * x - b).norm(), 1e-12 * b.norm());
}

// A coarse mesh that is all Dirichlet boundary (one cell, every node fixed): on level 1 the one free dof carries
// 2^d coarse functions, so the coarse matrix is singular though the problem is not. The hierarchy tells this from a
// floating body (the coarse null vectors vanish under the truncated prolongation) and the cycle still converges
// like multigrid on every level; the floating bodies below still throw.
TEST(LinearMultigrid, CoarseLevelWithoutFreeDofs) {
  for (Pde pde : {Pde::laplace, Pde::elasticity})
    for (int dim : {2, 3})
      for (int L = 1; L <= (dim == 2 ? 6 : 4); ++L) {
        const auto p = make_problem(dim, pde, 2, L);
        MultigridOptions o;
        o.block_size = p.bs;
        LinearMultigrid mg(p.A, p.fixed, p.P, o);
        Vector b = random_vector(p.A.rows(), 5);
        zero_masked(b, p.fixed);
        Vector x = Vector::Zero(p.A.rows());
        LinearMultigridStep step(mg, b);
        LoopOptions lo;
        lo.tolerance = 1e-10;
        const SolveResult res = solve_loop(step, x, EnergyNorm(p.A), lo);
        SCOPED_TRACE(std::to_string(dim) + "D, level " + std::to_string(L));
        EXPECT_TRUE(res.converged) << res.reason;
        EXPECT_LE(res.rate, 0.6);
        EXPECT_LT((p.A * x - b).norm(), 1e-8 * b.norm());
        EXPECT_GE(mg.hierarchy().timings().regularized_coarse_factorizations, L == 1 ? 1 : 0);
      }
}

TEST(LinearMultigrid, SingularCoarseMatrixThrows) {
  // Pure Neumann Laplacian and an elastic body without any Dirichlet data.
  for (Pde pde : {Pde::laplace, Pde::elasticity}) {
    const Grid g{2, fine_n(3, 3)};
    const int bs = block_size(pde, 2);
    const Matrix A = assemble(g, pde);
    MultigridOptions o;
    o.block_size = bs;
    try {
      LinearMultigrid mg(A, DofMask(A.rows(), 0), prolongations(2, 3, 3, bs), o);
      ADD_FAILURE() << "no exception for a floating body";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("not positive definite"), std::string::npos) << what;
      EXPECT_NE(what.find("Dirichlet"), std::string::npos) << what;
    }
  }
  // Elasticity fixed in one component only: rigid translation in y left free.
  const Grid g{2, fine_n(3, 3)};
  DofMask fixed = face_x0(g, 2);
  for (size_t i = 1; i < fixed.size(); i += 2) fixed[i] = 0;
  const Matrix A = identity_rows_cols(assemble(g, Pde::elasticity), fixed);
  MultigridOptions o;
  o.block_size = 2;
  EXPECT_THROW(LinearMultigrid(A, fixed, prolongations(2, 3, 3, 2), o), std::runtime_error);
}

// An indefinite matrix (a Helmholtz-like K − σI with σ above K's smallest
// eigenvalue, diagonal still positive): its coarse Galerkin matrix is
// indefinite, an error by default; with shift_indefinite the coarsest level
// is factorised shifted and the cycle exists (for nonconvex models whose
// coarse correction the line search checks).
TEST(LinearMultigrid, IndefiniteCoarseMatrixShiftedOnRequest) {
  const LinearProblem p = make_problem(2, Pde::laplace, 5, 2);
  // σ = 1.3 × the Rayleigh quotient of the smoothest mode sin(πx) sin(πy).
  Vector v(p.A.rows());
  for (long i = 0; i < v.size(); ++i) {
    const auto c = p.grid.coords(i);
    v[i] = p.fixed[i] ? 0.0 : std::sin(M_PI * c[0] * p.grid.h()) * std::sin(M_PI * c[1] * p.grid.h());
  }
  const double sigma = 1.3 * v.dot(p.A * v) / v.dot(v);
  Matrix A = p.A;
  for (long i = 0; i < A.rows(); ++i)
    if (!p.fixed[i]) A.coeffRef(i, i) -= sigma;
  MultigridOptions o;
  EXPECT_THROW(LinearMultigrid(A, p.fixed, p.P, o), std::runtime_error);
  o.coarse_solver.shift_indefinite = true;
  LinearMultigrid mg(A, p.fixed, p.P, o);
  EXPECT_EQ(mg.timings().regularized_coarse_factorizations, 1);
  Vector x = Vector::Zero(A.rows()), b = random_vector(A.rows(), 3);
  zero_masked(b, p.fixed);
  mg.cycle(b, x);
  EXPECT_TRUE(x.allFinite());
}

TEST(LinearMultigrid, TruncationUpdatesEqualFullRecompute) {
  // The rank-two updates and the dirty rows must give the matrices, dead
  // coarse dofs and cycles of a full recomputation, through
  // windows that freeze whole nodes (so that coarse functions die) and
  // release them again (so that they come back).
  const auto p = make_problem(2, Pde::elasticity, 3, 4, true);
  // D A D with a random diagonal D: values that do not cancel exactly in
  // binary, so that round-off left in a dead row would show.
  const Vector d = (random_vector(p.A.rows(), 21).array().abs() + 0.5).matrix();
  Matrix A = d.asDiagonal() * p.A * d.asDiagonal();
  A.makeCompressed();
  MultigridOptions o;
  o.block_size = 2;
  LinearMultigrid incremental(A, p.fixed, p.P, o), dirty(A, p.fixed, p.P, o), full(A, p.fixed, p.P, o);
  const Grid& g = p.grid;
  Vector b = random_vector(A.rows(), 8);
  long deaths = 0, revivals = 0;
  std::set<int> levels_with_transitions;
  std::vector<DofMask> dead_before(full.n_levels());
  for (int round = 0; round < 6; ++round) {
    // Rounds 0-2: the normal dofs of a moving window of the top face; 3-4:
    // every dof of a moving square inside; 5: nothing frozen.
    DofMask frozen(p.A.rows(), 0);
    for (long node = 0; node < g.nodes(); ++node) {
      const auto c = g.coords(node);
      if (round < 3 && c[1] == g.n - 1 && c[0] >= 3 * round && c[0] < 3 * round + 12) frozen[2 * node + 1] = 1;
      const int x0 = round == 3 ? 2 : 10;  // 17 × 17 nodes: dead coarse dofs on two levels
      if ((round == 3 || round == 4) && c[0] >= x0 && c[0] < x0 + 17 && c[1] >= 6 && c[1] < 23)
        frozen[2 * node] = frozen[2 * node + 1] = 1;
    }
    incremental.set_truncation(frozen, TruncationUpdate::rank_two);
    dirty.set_truncation(frozen, TruncationUpdate::dirty_rows);
    full.set_truncation(frozen, TruncationUpdate::full);
    for (int l = 0; l < full.n_levels(); ++l) {
      const Matrix& F = full.hierarchy().matrix(l);
      for (const LinearMultigrid* mg : {&incremental, &dirty}) {
        const Matrix D = mg->hierarchy().matrix(l) - F;
        EXPECT_LT(D.cwiseAbs().sum(), 1e-12 * F.cwiseAbs().sum()) << "round " << round << " level " << l;
        EXPECT_EQ(mg->hierarchy().mask(l), full.hierarchy().mask(l)) << "round " << round << " level " << l;
      }
      if (l < full.n_levels() - 1) {
        // A dead coarse function's row is the unit row, exactly (no round-off
        // left by the updates for CHOLMOD to pivot on).
        const Matrix& M = incremental.hierarchy().matrix(l);
        for (int I = 0; I < M.rows(); ++I)
          if (incremental.hierarchy().mask(l)[I])
            for (Matrix::InnerIterator it(M, I); it; ++it) ASSERT_EQ(it.value(), it.col() == I ? 1.0 : 0.0);
        const DofMask& now = full.hierarchy().mask(l);
        for (size_t i = 0; i < now.size() && !dead_before[l].empty(); ++i) {
          deaths += now[i] && !dead_before[l][i];
          if (now[i] != dead_before[l][i]) levels_with_transitions.insert(l);
          revivals += !now[i] && dead_before[l][i];
        }
        dead_before[l] = now;
      }
    }
    Vector xf = Vector::Zero(p.A.rows());
    full.cycle(b, xf);
    for (LinearMultigrid* mg : {&incremental, &dirty}) {
      Vector x = Vector::Zero(p.A.rows());
      mg->cycle(b, x);
      EXPECT_LT((x - xf).norm(), 1e-12 * xf.norm()) << "round " << round;
      for (long i = 0; i < x.size(); ++i)
        if (frozen[i] || p.fixed[i]) ASSERT_EQ(x[i], 0.0);
    }
  }
  EXPECT_GT(deaths, 0);
  EXPECT_GT(revivals, 0);
  EXPECT_GE(levels_with_transitions.size(), 2u);  // the changes carried below the first coarse level
  EXPECT_GT(incremental.timings().rows_updated, 0);
  EXPECT_LT(dirty.timings().rows_recomputed, full.timings().rows_recomputed / 3);
}

TEST(LinearMultigrid, IncrementalTruncationTakesDirtyRowsForALargeChangeAndRankTwoForSmallOnes) {
  // The default chooses per level: a large change (a nested start freezes a
  // whole disk at once) goes by dirty rows, since each of its rank-two
  // changes would be carried to every level; small changes repeated often
  // buy the rank-two set-up and go by rank-two changes, down to the level
  // where the dirty set is smaller. Either way the matrices equal a full
  // recomputation.
  const auto p = make_problem(2, Pde::laplace, 3, 6);  // 129 × 129 nodes, 7 levels
  const Vector d = (random_vector(p.A.rows(), 5).array().abs() + 0.5).matrix();
  Matrix A = d.asDiagonal() * p.A * d.asDiagonal();
  A.makeCompressed();
  LinearMultigrid chosen(A, p.fixed, p.P, MultigridOptions{}), full(A, p.fixed, p.P, MultigridOptions{});
  const Grid& g = p.grid;
  const double c = 0.5 * (g.n - 1);
  long updated_after_first = -1;
  for (int round = 0; round < 40; ++round) {
    // A disk of radius 20 nodes, then its radius moving by a fraction of a
    // node per round: a ring of changed dofs.
    const double radius = 20.0 + 0.37 * round;
    DofMask frozen(A.rows(), 0);
    for (long node = 0; node < g.nodes(); ++node) {
      const auto x = g.coords(node);
      frozen[node] = std::hypot(x[0] - c, x[1] - c) < radius;
    }
    chosen.set_truncation(frozen, TruncationUpdate::incremental);
    full.set_truncation(frozen, TruncationUpdate::full);
    for (int l = 0; l < full.n_levels(); ++l) {
      const Matrix D = chosen.hierarchy().matrix(l) - full.hierarchy().matrix(l);
      ASSERT_LT(D.cwiseAbs().sum(), 1e-12 * full.hierarchy().matrix(l).cwiseAbs().sum())
          << "round " << round << " level " << l;
      ASSERT_EQ(chosen.hierarchy().mask(l), full.hierarchy().mask(l)) << "round " << round << " level " << l;
    }
    if (round == 0) {
      updated_after_first = chosen.timings().rows_updated;
      EXPECT_GT(chosen.timings().rows_recomputed, 0);
    }
  }
  EXPECT_EQ(updated_after_first, 0);            // the disk: dirty rows from the first coarse level on
  EXPECT_GT(chosen.timings().rows_updated, 0);  // the rings: rank-two changes on some levels
  Vector b = random_vector(A.rows(), 9), x = Vector::Zero(A.rows()), xf = Vector::Zero(A.rows());
  chosen.cycle(b, x);
  full.cycle(b, xf);
  EXPECT_LT((x - xf).norm(), 1e-12 * xf.norm());
}

TEST(LinearMultigrid, AStructurallyUnsymmetricMatrixGetsItsTruncationByDirtyRows) {
  // The rank-two updates need C_JI's position for every C_IJ; an explicit
  // zero stored on one side of A only makes the coarse pattern unsymmetric,
  // and the update must fall back to dirty rows with the same result.
  const auto p = make_problem(2, Pde::laplace, 3, 3);
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < p.A.outerSize(); ++i)
    for (Matrix::InnerIterator it(p.A, i); it; ++it) t.emplace_back(it.row(), it.col(), it.value());
  const int near = static_cast<int>(p.grid.index({2, 2, 0})), far = static_cast<int>(p.grid.index({12, 12, 0}));
  ASSERT_FALSE(p.fixed[near] || p.fixed[far]);  // fixed rows are cut from P_L, and their couplings with them
  t.emplace_back(near, far, 0.0);
  Matrix A(p.A.rows(), p.A.cols());
  A.setFromTriplets(t.begin(), t.end());
  A.makeCompressed();
  ASSERT_EQ(A.nonZeros(), p.A.nonZeros() + 1);
  LinearMultigrid incremental(A, p.fixed, p.P), full(A, p.fixed, p.P);
  DofMask frozen(A.rows(), 0);
  for (long i = 0; i < A.rows(); i += 3) frozen[i] = !p.fixed[i];
  incremental.set_truncation(frozen, TruncationUpdate::incremental);
  full.set_truncation(frozen, TruncationUpdate::full);
  for (int l = 0; l < full.n_levels(); ++l) {
    const Matrix D = incremental.hierarchy().matrix(l) - full.hierarchy().matrix(l);
    EXPECT_LT(D.cwiseAbs().sum(), 1e-12 * full.hierarchy().matrix(l).cwiseAbs().sum()) << "level " << l;
  }
  EXPECT_EQ(incremental.timings().rows_updated, 0);
  EXPECT_GT(incremental.timings().rows_recomputed, 0);
}

TEST(LinearMultigrid, AnOutdatedCoarseFactorPreconditionsCgUntilItNoLongerServes) {
  // After each truncation change the coarsest matrix differs from the one
  // factorised. With stale_factor_steps the coarse solve is CG with the old
  // factor: to a tight tolerance the cycle must equal the one with a fresh
  // factor, without any refactorisation; allowed too few CG steps, the
  // factor is renewed and the cycle is exact again.
  const auto p = make_problem(2, Pde::elasticity, 3, 4, true);
  MultigridOptions exact_o, cg_o, short_o;
  exact_o.block_size = cg_o.block_size = short_o.block_size = 2;
  cg_o.coarse_solver.stale_factor_steps = 200;
  cg_o.coarse_solver.stale_factor_tolerance = 1e-11;
  short_o.coarse_solver.stale_factor_steps = 1;
  short_o.coarse_solver.stale_factor_tolerance = 1e-11;
  LinearMultigrid exact(p.A, p.fixed, p.P, exact_o), cg(p.A, p.fixed, p.P, cg_o), one_step(p.A, p.fixed, p.P, short_o);
  const Grid& g = p.grid;
  const Vector b = random_vector(p.A.rows(), 5);
  for (int round = 0; round < 3; ++round) {
    DofMask frozen(p.A.rows(), 0);
    for (long node = 0; node < g.nodes(); ++node) {
      const auto c = g.coords(node);
      if (c[1] == g.n - 1 && c[0] >= 4 * round && c[0] < 4 * round + 14) frozen[2 * node + 1] = 1;
    }
    for (LinearMultigrid* mg : {&exact, &cg, &one_step}) mg->set_truncation(frozen);
    Vector xe = Vector::Zero(p.A.rows()), xc = xe, x1 = xe;
    exact.cycle(b, xe);
    cg.cycle(b, xc);
    one_step.cycle(b, x1);
    EXPECT_LT((xc - xe).norm(), 1e-9 * xe.norm()) << "round " << round;
    EXPECT_LT((x1 - xe).norm(), 1e-12 * xe.norm()) << "round " << round;
  }
  EXPECT_EQ(exact.timings().coarse_refactorizations, 3);
  EXPECT_EQ(cg.timings().coarse_refactorizations, 0);
  EXPECT_EQ(cg.timings().stale_coarse_solves, 3);
  EXPECT_GE(cg.timings().stale_coarse_steps, 6);  // the changes are not of rank 1
  EXPECT_EQ(one_step.timings().coarse_refactorizations, 3);
  std::printf("outdated coarse factor: %ld CG steps in 3 coarse solves, 0 refactorisations (exact: 3)\n",
              cg.timings().stale_coarse_steps);
}

TEST(LinearMultigrid, ZeroProlongationColumnsAreDeadCoarseDofs) {
  // A coarse dof whose column of P_l is zero (the mortar basis change drops
  // the coarse glued slave dofs that way, apps/constrained_solve.cc) is
  // dead: unit diagonal, masked, and the 1 never reaches the coarser levels.
  // One column is removed structurally, one keeps explicit zeros, on two
  // levels.
  const auto p = make_problem(2, Pde::laplace, 3, 3);
  std::vector<Matrix> P = p.P;
  const Grid coarse2{2, fine_n(3, 2)}, coarse1{2, fine_n(3, 1)};
  const std::vector<int> dead2 = {coarse2.n + 2, 4 * coarse2.n + 4};  // interior nodes of level 2
  const std::vector<int> dead1 = {2 * coarse1.n + 2};                 // interior node of level 1
  auto kill = [](Matrix& Pl, const std::vector<int>& cols) {
    Pl.prune([&](int, int c, double) { return c != cols[0]; });
    for (int k = 0; k < Pl.outerSize(); ++k)
      for (Matrix::InnerIterator it(Pl, k); it; ++it)
        if (std::find(cols.begin() + 1, cols.end(), it.col()) != cols.end()) it.valueRef() = 0.0;
    Pl.makeCompressed();
  };
  kill(P[2], dead2);
  kill(P[1], dead1);
  LinearMultigrid mg(p.A, p.fixed, P, {});
  const GalerkinHierarchy& h = mg.hierarchy();
  // The references: plain Galerkin products with the dead rows removed.
  // Dead are the listed dofs and those whose fine children are all fixed
  // (two corners of the triangulated square): zero reference diagonal.
  auto galerkin = [](const Matrix& Pl, const Matrix& A) { return Matrix(Matrix(Pl.transpose()) * A * Pl); };
  auto dead_of = [](const Matrix& C) {
    DofMask m(C.rows(), 0);
    for (long I = 0; I < C.rows(); ++I) m[I] = C.coeff(I, I) == 0.0;
    return m;
  };
  const Matrix A2 = galerkin(truncate_rows(P[2], p.fixed), p.A);
  const DofMask m2 = dead_of(A2);
  const Matrix A1 = galerkin(truncate_rows(P[1], m2), A2);
  const DofMask m1 = dead_of(A1);
  const Matrix A0 = galerkin(truncate_rows(P[0], m1), A1);
  for (int I : dead2) EXPECT_TRUE(m2[I]);
  for (int I : dead1) EXPECT_TRUE(m1[I]);
  const Matrix* ref[] = {&A0, &A1, &A2};
  const DofMask* dead[] = {nullptr, &m1, &m2};
  for (int l = 0; l <= 2; ++l) {
    Matrix expected = *ref[l];
    for (long I = 0; I < expected.rows(); ++I) {
      const bool is_dead = dead[l] && (*dead[l])[I];
      EXPECT_EQ(h.mask(l)[I], is_dead ? 1 : 0) << "level " << l << " dof " << I;
      if (is_dead) expected.coeffRef(I, I) = 1.0;
    }
    const Matrix D = h.matrix(l) - expected;
    EXPECT_LT(D.cwiseAbs().sum(), 1e-12 * expected.cwiseAbs().sum()) << "level " << l;
  }
  // The smaller coarse spaces still give a convergent V-cycle whose dead
  // dofs receive nothing.
  Vector b = random_vector(p.A.rows(), 3);
  zero_masked(b, p.fixed);
  Vector x = Vector::Zero(p.A.rows());
  for (int k = 0; k < 40; ++k) mg.cycle(b, x);
  EXPECT_LT((p.A * x - b).norm(), 1e-10 * b.norm());
  EXPECT_LT(measure_rate(mg, p), 0.6);  // 0.53: V(2,2) with three interior coarse functions gone
}

}  // namespace
}  // namespace cmg::solver
