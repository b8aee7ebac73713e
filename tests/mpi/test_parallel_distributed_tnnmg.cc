// TNNMG on the distributed hierarchy against the serial TNNMG, on every rank
// count the test is started with: the same solution (energy norm), the same
// active set, iteration counts within two of the serial ones, and an energy
// that never rises — for a scalar obstacle problem and for a 3D elastic body
// pressed onto a curved rigid foundation (a box on the normal component u_z).
#include <gtest/gtest.h>

#include <cstdio>

#include "mpi/box_problems.hh"
#include "parallel/distributed_tnnmg.hh"

namespace cmg::parallel {
namespace {

using test::Problem;

class DistributedTnnmgTest : public ::testing::TestWithParam<Problem> {};

TEST_P(DistributedTnnmgTest, AgreesWithTheSerialTnnmg) {
  const Problem p = GetParam();
  const double tolerance = 1e-10;
  const test::SerialSolution serial = test::serial_solution(p, "tnnmg", tolerance);
  const auto dp = test::distributed_problem(p);
  DistributedTnnmgOptions to;
  to.tolerance = tolerance;
  DistributedTnnmg solver(dp->hierarchy, dp->system, dp->lower, dp->upper, to);
  Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(dp->system.b, x.out()));
  CMG_PETSC_CALL(VecSet(x, 0.0));
  const DistributedTnnmgResult r = solver.solve(x);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.energy_increases, 0);

  const test::Agreement a = test::agreement(*dp, x, serial);
  if (dp->hierarchy.rank() != 0) return;
  EXPECT_LT(a.energy_norm_difference, 1e-8);
  EXPECT_GT(a.active_serial, 20);  // a real contact zone
  EXPECT_EQ(a.active_parallel, a.active_serial);
  EXPECT_LE(r.iterations, serial.iterations + 2);
  std::printf("%s TNNMG on %d ranks: %d iterations (serial %d), energy-norm difference %.2e, %ld active dofs\n",
              p.name.c_str(), dp->hierarchy.n_ranks(), r.iterations, serial.iterations, a.energy_norm_difference,
              a.active_parallel);
}

INSTANTIATE_TEST_SUITE_P(Problems, DistributedTnnmgTest,
                         ::testing::Values(Problem{"membrane_tri3", grid::CellType::tri3, 4, 4, false},
                                           Problem{"membrane_quad4", grid::CellType::quad4, 4, 4, false},
                                           Problem{"foundation_tet4", grid::CellType::tet4, 2, 3, true},
                                           Problem{"foundation_hex8", grid::CellType::hex8, 2, 3, true}),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace cmg::parallel
