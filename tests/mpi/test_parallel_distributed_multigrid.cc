// Linear multigrid on the distributed hierarchy against the serial solvers,
// on every rank count the test is started with: the distributed rows equal
// the serial ones (A x for a nodal function, matched by coordinates), the
// mg-cg solution equals the serial direct solution in the energy norm, and
// the iteration count stays within two of the serial mg-cg's.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/assembly.hh"
#include "grid/grid_hierarchy.hh"
#include "mpi/parallel_test_support.hh"
#include "parallel/distributed_multigrid.hh"
#include "solver/block_structure.hh"
#include "solver/linear_solver.hh"
#include "test_contact_meshes.hh"

namespace cmg::parallel {
namespace {

using contact::BoundaryCondition;
using contact::Expression;
using contact::test::structured_mesh;

struct Problem {
  std::string name;
  grid::CellType type;
  int n, refinements;
  bool elasticity;
};

contact::LinearSystem assemble(const Problem& p, const grid::Mesh& mesh) {
  using Kind = BoundaryCondition::Kind;
  if (p.elasticity) {
    std::vector<BoundaryCondition> bcs(2);
    bcs[0].boundary = "left";
    for (int k = 0; k < mesh.dim; ++k) bcs[0].value[k] = Expression(0.0);
    bcs[1].boundary = "right";
    bcs[1].kind = Kind::neumann;
    bcs[1].value[0] = Expression("0.1*y");
    bcs[1].value[1] = Expression(-0.2);
    contact::LinearElasticMaterial mat;
    mat.young = 1.0;
    mat.poisson = 0.3;
    return contact::assemble_elasticity(mesh, {{1, mat}}, contact::VectorExpression{0.0, -1.0, 0.5}, bcs);
  }
  std::vector<BoundaryCondition> bcs(2);
  bcs[0].boundary = "left";
  bcs[0].value[0] = Expression("1 + x*y");
  bcs[1].boundary = "top";
  bcs[1].value[0] = Expression("x*x");
  return contact::assemble_laplace(mesh, {{1, 1.0}}, Expression("1 + 4*x"), bcs);
}

class DistributedMultigridTest : public ::testing::TestWithParam<Problem> {};

TEST_P(DistributedMultigridTest, AgreesWithTheSerialSolution) {
  const Problem p = GetParam();
  const grid::Mesh coarse = structured_mesh(p.type, p.n, 0.2);
  // Serial reference: the direct solution, and mg-cg's iteration count.
  const grid::GridHierarchy serial(coarse, p.refinements, nullptr, grid::TetRefinement::shortest_diagonal,
                                   grid::NodeOrdering::refinement);
  const contact::LinearSystem s = assemble(p, serial.finest());
  const int d = s.block_size;
  solver::Vector u = s.dirichlet_values;
  solver::LinearSolveOptions lo;
  solver::solve_linear("direct", s.A, s.b, s.fixed, {}, d, u, lo);
  std::vector<solver::Matrix> Ps;
  for (int l = 1; l < serial.n_levels(); ++l) Ps.push_back(solver::expand_blocks(serial.prolongation(l), d));
  solver::Vector u_mg = s.dirichlet_values;
  lo.tolerance = 1e-10;
  const solver::LinearSolveOutcome serial_mg = solver::solve_linear("mg-cg", s.A, s.b, s.fixed, Ps, d, u_mg, lo);

  const DistributedGridHierarchy h(MPI_COMM_WORLD, coarse, p.refinements);
  const contact::LinearSystem local = assemble(p, h.finest().mesh);
  const DistributedLinearSystem sys = distribute(h, h.n_levels() - 1, local);
  const int owned = h.finest().n_owned_nodes * d;

  // The rows: A f for f(x) = a smooth function, against the serial product.
  auto f = [](const grid::Point& x, int k) { return std::sin(1.0 + x[0] + 2 * k) * std::cos(x[1] - 0.5 * x[2]); };
  Handle<Vec> fx, Af;
  CMG_PETSC_CALL(MatCreateVecs(sys.A, fx.out(), Af.out()));
  PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArray(fx, &a));
  for (int i = 0; i < owned; ++i) a[i] = f(h.finest().mesh.nodes[i / d], i % d);
  CMG_PETSC_CALL(VecRestoreArray(fx, &a));
  CMG_PETSC_CALL(MatMult(sys.A, fx, Af));

  DistributedMultigridOptions mo;
  mo.tolerance = 1e-10;
  const DistributedMultigridSolver mg(h, sys, mo);
  Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(sys.b, x.out()));
  CMG_PETSC_CALL(VecCopy(sys.b, x));
  CMG_PETSC_CALL(VecGetArray(x, &a));
  for (int i = 0; i < owned; ++i)
    if (!sys.fixed[i]) a[i] = 0.0;
  CMG_PETSC_CALL(VecRestoreArray(x, &a));
  const DistributedSolveResult r = mg.solve(x);
  EXPECT_TRUE(r.converged) << r.reason;

  std::vector<double> x_all, Af_all, b_all;
  std::vector<grid::Point> xyz;
  gather_nodal(h, h.n_levels() - 1, owned_values(x), d, x_all, xyz);
  gather_nodal(h, h.n_levels() - 1, owned_values(Af), d, Af_all, xyz);
  if (h.rank() != 0) return;
  const std::vector<int> at = test::match_nodes(xyz, serial.finest().nodes);
  solver::Vector e = u, fs(u.size());
  for (std::size_t v = 0; v < at.size(); ++v)
    for (int k = 0; k < d; ++k) fs[at[v] * d + k] = f(xyz[v], k);
  const solver::Vector Afs = s.A * fs;
  double row_error = 0.0;
  for (std::size_t v = 0; v < at.size(); ++v)
    for (int k = 0; k < d; ++k) {
      e[at[v] * d + k] -= x_all[v * d + k];
      row_error = std::max(row_error, std::abs(Af_all[v * d + k] - Afs[at[v] * d + k]));
    }
  EXPECT_LT(row_error, 1e-12 * Afs.cwiseAbs().maxCoeff());
  const double error = std::sqrt(e.dot(s.A * e) / u.dot(s.A * u));
  EXPECT_LT(error, 1e-8);
  EXPECT_LE(r.iterations, serial_mg.result.iterations + 2)
      << "serial mg-cg " << serial_mg.result.iterations << ", distributed " << r.iterations;
  std::printf("%s on %d ranks: %d mg-cg iterations (serial %d), energy-norm difference %.2e\n", p.name.c_str(),
              h.n_ranks(), r.iterations, serial_mg.result.iterations, error);
}

INSTANTIATE_TEST_SUITE_P(Problems, DistributedMultigridTest,
                         ::testing::Values(Problem{"laplace_quad4", grid::CellType::quad4, 4, 4, false},
                                           Problem{"laplace_tri3", grid::CellType::tri3, 4, 4, false},
                                           Problem{"elasticity_tet4", grid::CellType::tet4, 2, 3, true},
                                           Problem{"elasticity_hex8", grid::CellType::hex8, 2, 3, true}),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace cmg::parallel
