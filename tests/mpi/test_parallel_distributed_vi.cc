// PETSc's VI Newton methods on the distributed problem against the serial
// TNNMG, on every rank count the test is started with: stopped at 1e-10, the
// solutions agree to 1e-8 in the energy norm with the same active set, for
// the membrane obstacle problem and the 3D body on a curved foundation —
// with BoomerAMG, and (rsls) with PCMG on ContactMG's prolongations through
// the DMShell hierarchy.
#include <gtest/gtest.h>

#include <cstdio>
#include <utility>

#include "mpi/box_problems.hh"
#include "parallel/distributed_vi.hh"

namespace cmg::parallel {
namespace {

struct Case {
  test::Problem problem;
  VariationalInequalityMethod method;
  bool multigrid;
};

/// The VI solve of dp from zero (converged asserted) and its agreement with `serial`.
std::pair<DistributedViResult, test::Agreement> solve_from_zero(const test::DistributedProblem& dp,
                                                                const DistributedViOptions& vo,
                                                                const test::SerialSolution& serial) {
  Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(dp.system.b, x.out()));
  CMG_PETSC_CALL(VecSet(x, 0.0));
  const DistributedViResult r = solve_variational_inequality(dp.system, dp.lower, dp.upper, x, vo);
  EXPECT_TRUE(r.converged) << r.reason;
  return {r, test::agreement(dp, x, serial)};
}

class DistributedViTest : public ::testing::TestWithParam<Case> {};

TEST_P(DistributedViTest, AgreesWithTheSerialTnnmg) {
  const auto [p, method, multigrid] = GetParam();
  const test::SerialSolution serial = test::serial_solution(p, "tnnmg", 1e-12);
  const auto dp = test::distributed_problem(p);
  DistributedViOptions vo;
  vo.method = method;
  vo.tolerance = 1e-10;
  if (multigrid) vo.hierarchy = &dp->hierarchy;
  const auto [r, a] = solve_from_zero(*dp, vo, serial);
  if (dp->hierarchy.rank() != 0) return;
  EXPECT_LT(a.energy_norm_difference, 1e-8);
  EXPECT_EQ(a.active_parallel, a.active_serial);
  std::printf("%s %s (%s) on %d ranks: %d Newton steps, %ld Krylov iterations, difference to TNNMG %.2e\n",
              p.name.c_str(), method == VariationalInequalityMethod::rsls ? "rsls" : "ssls",
              multigrid ? "PCMG" : "BoomerAMG", dp->hierarchy.n_ranks(), r.iterations, r.linear_iterations,
              a.energy_norm_difference);
}

using M = VariationalInequalityMethod;
const test::Problem membrane{"membrane_tri3", grid::CellType::tri3, 4, 4, false};
// BoomerAMG on 3D elasticity is slow (no rigid modes in the reduced
// matrices): the smaller mesh, 2,187 dofs.
const test::Problem small_foundation{"foundation_tet4", grid::CellType::tet4, 2, 2, true};
const test::Problem foundation{"foundation_hex8", grid::CellType::hex8, 2, 3, true};

INSTANTIATE_TEST_SUITE_P(Problems, DistributedViTest,
                         ::testing::Values(Case{membrane, M::rsls, false}, Case{membrane, M::ssls, false},
                                           Case{membrane, M::rsls, true}, Case{small_foundation, M::rsls, false},
                                           Case{small_foundation, M::ssls, false}, Case{foundation, M::rsls, true}),
                         [](const auto& info) {
                           return info.param.problem.name +
                                  (info.param.method == M::rsls ? std::string("_rsls") : std::string("_ssls")) +
                                  (info.param.multigrid ? "_pcmg" : "_boomeramg");
                         });

// The reduced-space method is an active-set method: its small steps while
// the active set still grows are no convergence. With a loose step
// tolerance (3e-2) and exact inner solves it must still stop only on a step
// that left the active set as it was — then it has the discrete solution
// (the active set of TNNMG's, the difference the inner solves' round-off).
// The step test alone stopped there after 9 steps, 5.9e-3 from the solution
// with the active set still moving.
TEST(DistributedVi, TheReducedSpaceMethodStopsOnlyOnASettledActiveSet) {
  const test::SerialSolution serial = test::serial_solution(membrane, "tnnmg", 1e-12);
  const auto dp = test::distributed_problem(membrane);
  DistributedViOptions vo;
  vo.method = M::rsls;
  vo.tolerance = 3e-2;
  vo.linear_tolerance = 1e-12;
  vo.hierarchy = &dp->hierarchy;
  const auto [r, a] = solve_from_zero(*dp, vo, serial);
  if (dp->hierarchy.rank() != 0) return;
  EXPECT_EQ(a.active_parallel, a.active_serial);
  EXPECT_LT(a.energy_norm_difference, 1e-9);
  std::printf("rsls at step tolerance 3e-2 on %d ranks: %d Newton steps, difference to TNNMG %.2e\n",
              dp->hierarchy.n_ranks(), r.iterations, a.energy_norm_difference);
}

}  // namespace
}  // namespace cmg::parallel
