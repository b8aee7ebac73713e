// TNNMG on the distributed hierarchy against the serial TNNMG, on every rank
// count the test is started with: the same solution (energy norm), the same
// active set, iteration counts within two of the serial ones, and an energy
// that never rises — for a scalar obstacle problem and for a 3D elastic body
// pressed onto a curved rigid foundation (a box on the normal component u_z).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "contact/assembly.hh"
#include "grid/grid_hierarchy.hh"
#include "mpi/box_problems.hh"
#include "mpi/parallel_test_support.hh"
#include "parallel/distributed_tnnmg.hh"
#include "solver/block_structure.hh"
#include "solver/box_solver.hh"
#include "test_contact_meshes.hh"

namespace cmg::parallel {
namespace {

using contact::test::structured_mesh;
using test::assemble;
using test::bounds;
using test::inf;
using test::Problem;

class DistributedTnnmgTest : public ::testing::TestWithParam<Problem> {};

TEST_P(DistributedTnnmgTest, AgreesWithTheSerialTnnmg) {
  const Problem p = GetParam();
  const grid::Mesh coarse = structured_mesh(p.type, p.n, 0.2);
  const double tolerance = 1e-10;

  const grid::GridHierarchy serial(coarse, p.refinements, nullptr, grid::TetRefinement::shortest_diagonal,
                                   grid::NodeOrdering::refinement);
  const contact::LinearSystem s = assemble(p, serial.finest());
  const int d = s.block_size;
  solver::Vector lo(s.b.size()), hi(s.b.size());
  for (long i = 0; i < s.b.size(); ++i) {
    const auto [l, u] = bounds(p, serial.finest().nodes[i / d], static_cast<int>(i % d));
    lo[i] = s.fixed[i] ? s.dirichlet_values[i] : l;
    hi[i] = s.fixed[i] ? s.dirichlet_values[i] : u;
  }
  const solver::BoxConstrainedProblem problem(s.A, s.b, lo, hi, d);
  std::vector<solver::Matrix> Ps;
  for (int l = 1; l < serial.n_levels(); ++l) Ps.push_back(solver::expand_blocks(serial.prolongation(l), d));
  auto tnnmg = solver::make_box_solver("tnnmg", problem, Ps);
  solver::Vector u = solver::Vector::Zero(s.b.size());
  solver::BoxLoopOptions bo;
  bo.loop.tolerance = tolerance;
  const solver::BoxSolveResult serial_result = tnnmg->solve(u, bo);
  ASSERT_TRUE(serial_result.converged);

  const DistributedGridHierarchy h(MPI_COMM_WORLD, coarse, p.refinements);
  const DistributedLevel& fine = h.finest();
  const DistributedLinearSystem sys = distribute(h, h.n_levels() - 1, assemble(p, fine.mesh));
  const PetscInt owned = static_cast<PetscInt>(fine.n_owned_nodes) * d;
  std::vector<double> lower(owned), upper(owned);
  {
    const PetscScalar* b = nullptr;
    CMG_PETSC_CALL(VecGetArrayRead(sys.b, &b));
    for (PetscInt i = 0; i < owned; ++i) {
      const auto [l, up] = bounds(p, fine.mesh.nodes[i / d], static_cast<int>(i % d));
      lower[i] = sys.fixed[i] ? b[i] : l;
      upper[i] = sys.fixed[i] ? b[i] : up;
    }
    CMG_PETSC_CALL(VecRestoreArrayRead(sys.b, &b));
  }
  DistributedTnnmgOptions to;
  to.tolerance = tolerance;
  DistributedTnnmg solver(h, sys, lower, upper, to);
  Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(sys.b, x.out()));
  CMG_PETSC_CALL(VecSet(x, 0.0));
  const DistributedTnnmgResult r = solver.solve(x);
  EXPECT_TRUE(r.converged);
  EXPECT_EQ(r.energy_increases, 0);

  std::vector<double> x_all;
  std::vector<grid::Point> xyz;
  gather_nodal(h, h.n_levels() - 1, owned_values(x), d, x_all, xyz);
  if (h.rank() != 0) return;
  const std::vector<int> at = test::match_nodes(xyz, serial.finest().nodes);
  solver::Vector e = u;
  long active_serial = 0, active_parallel = 0;
  for (std::size_t v = 0; v < at.size(); ++v)
    for (int k = 0; k < d; ++k) {
      const long i = static_cast<long>(at[v]) * d + k;
      e[i] -= x_all[v * d + k];
      // Refinement may place a quad's centre an ulp apart from the serial
      // one, and the bound with it: active to 1e-12, not exactly.
      if (!s.fixed[i] && std::isfinite(lo[i])) {
        active_serial += u[i] - lo[i] <= 1e-12;
        active_parallel += x_all[v * d + k] - lo[i] <= 1e-12;
      }
    }
  const double error = std::sqrt(e.dot(s.A * e) / u.dot(s.A * u));
  EXPECT_LT(error, 1e-8);
  EXPECT_GT(active_serial, 20);  // a real contact zone
  EXPECT_EQ(active_parallel, active_serial);
  EXPECT_LE(r.iterations, serial_result.iterations + 2);
  std::printf("%s TNNMG on %d ranks: %d iterations (serial %d), energy-norm difference %.2e, %ld active dofs\n",
              p.name.c_str(), h.n_ranks(), r.iterations, serial_result.iterations, error, active_parallel);
}

INSTANTIATE_TEST_SUITE_P(Problems, DistributedTnnmgTest,
                         ::testing::Values(Problem{"membrane_tri3", grid::CellType::tri3, 4, 4, false},
                                           Problem{"membrane_quad4", grid::CellType::quad4, 4, 4, false},
                                           Problem{"foundation_tet4", grid::CellType::tet4, 2, 3, true},
                                           Problem{"foundation_hex8", grid::CellType::hex8, 2, 3, true}),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace cmg::parallel
