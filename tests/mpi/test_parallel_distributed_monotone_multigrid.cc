// Kornhuber's truncated monotone multigrid on the distributed hierarchy
// against the serial one (mmg), on every rank count the test is started
// with: the serial solution to 1e-8 in the energy norm with the same active
// set, the serial iteration count on one rank, an energy that never
// rises, the monotone obstacle restriction on every level (nodal P1/Q1
// weights), for the membrane obstacle problem and the 3D body on a curved
// foundation.
#include <gtest/gtest.h>

#include <cstdio>

#include "mpi/box_problems.hh"
#include "parallel/distributed_monotone_multigrid.hh"

namespace cmg::parallel {
namespace {

using test::Problem;

class DistributedMonotoneMultigridTest : public ::testing::TestWithParam<Problem> {};

TEST_P(DistributedMonotoneMultigridTest, AgreesWithTheSerialMonotoneMultigrid) {
  const Problem p = GetParam();
  const double tolerance = 1e-10;
  const test::SerialSolution serial = test::serial_solution(p, "mmg", tolerance);
  const auto dp = test::distributed_problem(p);
  DistributedMonotoneMultigridOptions mo;
  mo.tolerance = tolerance;
  DistributedMonotoneMultigrid solver(dp->hierarchy, dp->system, dp->lower, dp->upper, mo);
  Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(dp->system.b, x.out()));
  CMG_PETSC_CALL(VecSet(x, 0.0));
  const DistributedMonotoneMultigridResult r = solver.solve(x);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.energy_increases, 0);
  ASSERT_EQ(r.monotone_levels.size(), static_cast<std::size_t>(p.refinements));
  for (char m : r.monotone_levels) EXPECT_TRUE(m);

  const test::Agreement a = test::agreement(*dp, x, serial);
  if (dp->hierarchy.rank() != 0) return;
  EXPECT_LT(a.energy_norm_difference, 1e-8);
  EXPECT_GT(a.active_serial, 20);
  EXPECT_EQ(a.active_parallel, a.active_serial);
  // On one rank the sweeps are the serial ones: the serial iteration count.
  // Across ranks they run in the rank-coloured order (exact Gauß–Seidel in
  // another order): within two of it (with ℓ1 sweeps across ranks the hex8
  // body took 17 and 18 iterations on 2 and 4 ranks, serial 14).
  EXPECT_LE(r.iterations, serial.iterations + (dp->hierarchy.n_ranks() == 1 ? 0 : 2));
  std::printf("%s mmg on %d ranks: %d iterations (serial %d), %ld coarse cut-backs, energy-norm difference %.2e\n",
              p.name.c_str(), dp->hierarchy.n_ranks(), r.iterations, serial.iterations, r.cutbacks,
              a.energy_norm_difference);
}

INSTANTIATE_TEST_SUITE_P(Problems, DistributedMonotoneMultigridTest,
                         ::testing::Values(Problem{"membrane_tri3", grid::CellType::tri3, 4, 4, false},
                                           Problem{"foundation_hex8", grid::CellType::hex8, 2, 3, true}),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace cmg::parallel
