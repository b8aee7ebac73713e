// The primal-dual active-set method on the distributed hierarchy against the
// serial one, on every rank count the test is started with: the direct
// variant (MUMPS) takes the serial pdas-cholmod's steps, the multigrid
// variant (CG + the truncated V-cycle, Eisenstat–Walker forcing) ends within
// two steps of the serial pdas-mg, and both reach the serial solution (energy
// norm) with the same active set, for a scalar obstacle problem and a 3D
// elastic body on a curved rigid foundation.
#include <gtest/gtest.h>

#include <cstdio>

#include "mpi/box_problems.hh"
#include "parallel/distributed_pdas.hh"

namespace cmg::parallel {
namespace {

using test::Problem;

struct Case {
  Problem problem;
  DistributedPdasOptions::Inner inner;
};

class DistributedPdasTest : public ::testing::TestWithParam<Case> {};

TEST_P(DistributedPdasTest, TakesTheSerialStepsToTheSerialSolution) {
  const auto [p, inner] = GetParam();
  const double tolerance = 1e-10;
  const bool direct = inner == DistributedPdasOptions::Inner::direct;
  const test::SerialSolution serial = test::serial_solution(p, direct ? "pdas-cholmod" : "pdas-mg", tolerance);
  const auto dp = test::distributed_problem(p);
  DistributedPdasOptions po;
  po.inner = inner;
  po.tolerance = tolerance;
  DistributedPrimalDualActiveSet solver(dp->hierarchy, dp->system, dp->lower, dp->upper, po);
  Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(dp->system.b, x.out()));
  CMG_PETSC_CALL(VecSet(x, 0.0));
  const DistributedPdasResult r = solver.solve(x);
  EXPECT_TRUE(r.converged) << r.reason;
  ASSERT_EQ(r.kkt.size(), static_cast<std::size_t>(r.iterations + 1));
  EXPECT_LE(r.kkt.back(), tolerance);
  EXPECT_EQ(r.inner_not_converged, 0);
  for (int k : r.inner_iterations) EXPECT_EQ(k < 0, direct);

  const test::Agreement a = test::agreement(*dp, x, serial);
  if (dp->hierarchy.rank() != 0) return;
  EXPECT_LT(a.energy_norm_difference, 1e-8);
  EXPECT_GT(a.active_serial, 20);
  EXPECT_EQ(a.active_parallel, a.active_serial);
  if (direct)
    EXPECT_EQ(r.iterations, serial.iterations);
  else
    EXPECT_LE(std::abs(r.iterations - serial.iterations), 2);
  std::printf("%s %s on %d ranks: %d steps (serial %d), energy-norm difference %.2e, %ld active dofs\n", p.name.c_str(),
              name(inner), dp->hierarchy.n_ranks(), r.iterations, serial.iterations, a.energy_norm_difference,
              a.active_parallel);
}

INSTANTIATE_TEST_SUITE_P(
    Problems, DistributedPdasTest,
    ::testing::Values(
        Case{Problem{"membrane_tri3", grid::CellType::tri3, 4, 4, false}, DistributedPdasOptions::Inner::direct},
        Case{Problem{"membrane_quad4", grid::CellType::quad4, 4, 4, false}, DistributedPdasOptions::Inner::multigrid},
        Case{Problem{"foundation_tet4", grid::CellType::tet4, 2, 3, true}, DistributedPdasOptions::Inner::direct},
        Case{Problem{"foundation_hex8", grid::CellType::hex8, 2, 3, true}, DistributedPdasOptions::Inner::multigrid}),
    [](const auto& info) {
      return info.param.problem.name + "_" +
             (info.param.inner == DistributedPdasOptions::Inner::direct ? "direct" : "mg");
    });

}  // namespace
}  // namespace cmg::parallel
