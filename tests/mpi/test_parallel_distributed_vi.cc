// PETSc's VI Newton methods on the distributed problem against
// DistributedTnnmg, on every rank count the test is started with: both
// stopped at 1e-10, the solutions agree to 1e-8 in the energy norm, for the
// membrane obstacle problem and the 3D body on a curved foundation.
#include <gtest/gtest.h>

#include <cmath>

#include "mpi/box_problems.hh"
#include "parallel/distributed_tnnmg.hh"
#include "parallel/distributed_vi.hh"
#include "test_contact_meshes.hh"

namespace cmg::parallel {
namespace {

using contact::test::structured_mesh;

struct Case {
  test::Problem problem;
  VariationalInequalityMethod method;
};

class DistributedViTest : public ::testing::TestWithParam<Case> {};

TEST_P(DistributedViTest, AgreesWithDistributedTnnmg) {
  const test::Problem p = GetParam().problem;
  const DistributedGridHierarchy h(MPI_COMM_WORLD, structured_mesh(p.type, p.n, 0.2), p.refinements);
  const DistributedLevel& fine = h.finest();
  const DistributedLinearSystem sys = distribute(h, h.n_levels() - 1, test::assemble(p, fine.mesh));
  const int d = sys.block_size;
  const PetscInt owned = static_cast<PetscInt>(fine.n_owned_nodes) * d;
  std::vector<double> lower(owned), upper(owned);
  const PetscScalar* b = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(sys.b, &b));
  for (PetscInt i = 0; i < owned; ++i) {
    const auto [l, u] = test::bounds(p, fine.mesh.nodes[i / d], static_cast<int>(i % d));
    lower[i] = sys.fixed[i] ? b[i] : l;
    upper[i] = sys.fixed[i] ? b[i] : u;
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(sys.b, &b));

  Handle<Vec> x_tnnmg, x_vi, e, Ae;
  for (Vec* v : {x_tnnmg.out(), x_vi.out(), e.out(), Ae.out()}) CMG_PETSC_CALL(VecDuplicate(sys.b, v));
  DistributedTnnmgOptions to;
  to.tolerance = 1e-10;
  to.relative_to_iterate = true;
  CMG_PETSC_CALL(VecSet(x_tnnmg, 0.0));
  DistributedTnnmg tnnmg(h, sys, lower, upper, to);
  ASSERT_TRUE(tnnmg.solve(x_tnnmg).converged);

  DistributedViOptions vo;
  vo.method = GetParam().method;
  vo.tolerance = 1e-10;
  CMG_PETSC_CALL(VecSet(x_vi, 0.0));
  const DistributedViResult r = solve_variational_inequality(sys, lower, upper, x_vi, vo);
  EXPECT_TRUE(r.converged) << r.reason;

  CMG_PETSC_CALL(VecWAXPY(e, -1.0, x_tnnmg, x_vi));
  CMG_PETSC_CALL(MatMult(sys.A, e, Ae));
  PetscScalar eAe = 0, xAx = 0;
  CMG_PETSC_CALL(VecDot(e, Ae, &eAe));
  CMG_PETSC_CALL(MatMult(sys.A, x_tnnmg, Ae));
  CMG_PETSC_CALL(VecDot(x_tnnmg, Ae, &xAx));
  const double difference = std::sqrt(std::max(0.0, eAe) / xAx);
  EXPECT_LT(difference, 1e-8);
  if (h.rank() == 0)
    std::printf("%s %s on %d ranks: %d Newton steps, %ld Krylov iterations, difference to TNNMG %.2e\n", p.name.c_str(),
                vo.method == VariationalInequalityMethod::rsls ? "rsls" : "ssls", h.n_ranks(), r.iterations,
                r.linear_iterations, difference);
}

INSTANTIATE_TEST_SUITE_P(
    Problems, DistributedViTest,
    ::testing::Values(Case{{"membrane_tri3", grid::CellType::tri3, 4, 4, false}, VariationalInequalityMethod::rsls},
                      Case{{"membrane_tri3", grid::CellType::tri3, 4, 4, false}, VariationalInequalityMethod::ssls},
                      // BoomerAMG on 3D elasticity is slow (no rigid modes in the reduced
                      // matrices): the smaller mesh, 2,187 dofs.
                      Case{{"foundation_tet4", grid::CellType::tet4, 2, 2, true}, VariationalInequalityMethod::rsls},
                      Case{{"foundation_tet4", grid::CellType::tet4, 2, 2, true}, VariationalInequalityMethod::ssls}),
    [](const auto& info) {
      return info.param.problem.name +
             (info.param.method == VariationalInequalityMethod::rsls ? std::string("_rsls") : std::string("_ssls"));
    });

}  // namespace
}  // namespace cmg::parallel
