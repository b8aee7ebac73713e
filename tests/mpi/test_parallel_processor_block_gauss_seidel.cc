// The parallel projected Gauß–Seidel smoother on an obstacle problem, on
// every rank count the test is started with, in both descent forms: every
// sweep lowers the energy — in the rank-coloured order by exactly the change
// the sweep reports (exact Gauß–Seidel), with the ℓ1 diagonal by at least the
// majorant's decrease (the bound the header proves) — and the sweeps
// converge to the serial TNNMG solution.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "contact/assembly.hh"
#include "grid/grid_hierarchy.hh"
#include "mpi/parallel_test_support.hh"
#include "parallel/distributed_system.hh"
#include "parallel/processor_block_gauss_seidel.hh"
#include "solver/block_structure.hh"
#include "solver/box_solver.hh"
#include "test_contact_meshes.hh"

namespace cmg::parallel {
namespace {

using contact::test::structured_mesh;

/// A membrane pushed down onto a bowl: −Δu = −10, u = 0 on the boundary,
/// u ≥ ψ = −0.3 + ½|x − (½, ½)|².
contact::LinearSystem membrane(const grid::Mesh& mesh) {
  std::vector<contact::BoundaryCondition> bcs;
  for (const char* side : {"left", "right", "bottom", "top"}) {
    contact::BoundaryCondition bc;
    bc.boundary = side;
    bc.value[0] = contact::Expression(0.0);
    bcs.push_back(bc);
  }
  return contact::assemble_laplace(mesh, {{1, 1.0}}, contact::Expression(-10.0), bcs);
}

double obstacle(const grid::Point& p) {
  return -0.3 + 0.5 * ((p[0] - 0.5) * (p[0] - 0.5) + (p[1] - 0.5) * (p[1] - 0.5));
}

/// ½xᵀAx − bᵀx (collective).
double energy(Mat A, Vec b, Vec x) {
  Handle<Vec> Ax;
  CMG_PETSC_CALL(VecDuplicate(x, Ax.out()));
  CMG_PETSC_CALL(MatMult(A, x, Ax));
  PetscScalar xAx = 0, bx = 0;
  CMG_PETSC_CALL(VecDot(x, Ax, &xAx));
  CMG_PETSC_CALL(VecDot(b, x, &bx));
  return 0.5 * xAx - bx;
}

class CouplingTest : public ::testing::TestWithParam<RankCoupling> {};

TEST_P(CouplingTest, DescendsByTheReportedChangeAndConvergesToTheSerialTnnmgSolution) {
  const RankCoupling coupling = GetParam();
  const grid::Mesh coarse = structured_mesh(grid::CellType::tri3, 4, 0.2);
  const int refinements = 3;
  constexpr double inf = std::numeric_limits<double>::infinity();

  // Serial: TNNMG to round-off.
  const grid::GridHierarchy serial(coarse, refinements, nullptr, grid::TetRefinement::shortest_diagonal,
                                   grid::NodeOrdering::refinement);
  const contact::LinearSystem s = membrane(serial.finest());
  solver::Vector lo(s.b.size()), hi(s.b.size());
  for (int v = 0; v < serial.finest().n_nodes(); ++v) {
    lo[v] = s.fixed[v] ? s.dirichlet_values[v] : obstacle(serial.finest().nodes[v]);
    hi[v] = s.fixed[v] ? s.dirichlet_values[v] : inf;
  }
  const solver::BoxConstrainedProblem problem(s.A, s.b, lo, hi);
  std::vector<solver::Matrix> Ps;
  for (int l = 1; l < serial.n_levels(); ++l) Ps.push_back(serial.prolongation(l));
  auto tnnmg = solver::make_box_solver("tnnmg", problem, Ps);
  solver::Vector u = solver::Vector::Zero(s.b.size());
  solver::BoxLoopOptions bo;
  bo.loop.tolerance = 1e-14;
  bo.loop.max_iterations = 200;
  tnnmg->solve(u, bo);

  // Parallel: symmetric sweeps (forward, backward) from x = 0.
  const DistributedGridHierarchy h(MPI_COMM_WORLD, coarse, refinements);
  const DistributedLevel& fine = h.finest();
  const DistributedLinearSystem sys = distribute(h, h.n_levels() - 1, membrane(fine.mesh));
  std::vector<double> lower(fine.n_owned_nodes), upper(fine.n_owned_nodes);
  for (int v = 0; v < fine.n_owned_nodes; ++v) {
    lower[v] = sys.fixed[v] ? 0.0 : obstacle(fine.mesh.nodes[v]);
    upper[v] = sys.fixed[v] ? 0.0 : inf;
  }
  ProcessorBlockGaussSeidel gs(sys.A, lower, upper, coupling);
  Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(sys.b, x.out()));
  CMG_PETSC_CALL(VecSet(x, 0.0));
  double J = energy(sys.A, sys.b, x);
  int rises = 0, above_majorant = 0, not_exact = 0;
  for (int k = 0; k < 3000; ++k) {
    const double mine = gs.sweep(x, sys.b, k % 2 == 0 ? SweepOrder::forward : SweepOrder::backward);
    double bound = 0.0;  // Σ_p of the reported changes
    MPI_Allreduce(&mine, &bound, 1, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    const double J_new = energy(sys.A, sys.b, x);
    const double roundoff = 1e-14 * (1.0 + std::abs(J));
    EXPECT_LE(bound, roundoff);
    rises += J_new > J + roundoff;
    above_majorant += J_new - J > bound + roundoff;
    not_exact += std::abs(J_new - J - bound) > roundoff;
    J = J_new;
  }
  EXPECT_EQ(rises, 0);
  EXPECT_EQ(above_majorant, 0);
  if (coupling == RankCoupling::coloured) {
    EXPECT_EQ(not_exact, 0);  // exact Gauß–Seidel: the reported change is J's
  }

  std::vector<double> x_all;
  std::vector<grid::Point> xyz;
  gather_nodal(h, h.n_levels() - 1, owned_values(x), 1, x_all, xyz);
  if (h.rank() != 0) return;
  const std::vector<int> at = test::match_nodes(xyz, serial.finest().nodes);
  solver::Vector e = u;
  long active_serial = 0, active_parallel = 0;
  for (std::size_t v = 0; v < at.size(); ++v) {
    e[at[v]] -= x_all[v];
    if (!s.fixed[at[v]]) {
      active_serial += u[at[v]] == lo[at[v]];
      active_parallel += x_all[v] == obstacle(xyz[v]);
    }
  }
  const double error = std::sqrt(e.dot(s.A * e) / u.dot(s.A * u));
  EXPECT_LT(error, 1e-9);
  EXPECT_GT(active_serial, 100);  // a real contact zone
  EXPECT_EQ(active_parallel, active_serial);
  std::printf(
      "projected Gauss-Seidel (%s) on %d ranks: energy-norm difference to serial TNNMG %.2e, %ld active nodes\n",
      coupling == RankCoupling::coloured ? "coloured" : "l1", h.n_ranks(), error, active_parallel);
}

INSTANTIATE_TEST_SUITE_P(Couplings, CouplingTest, ::testing::Values(RankCoupling::coloured, RankCoupling::l1),
                         [](const auto& info) { return info.param == RankCoupling::coloured ? "coloured" : "l1"; });

/// Four dofs coupled by 0.9 (eigenvalues 3.7 and 0.1), spread over the
/// ranks: across ranks the hybrid sweep is Jacobi-like, and plain Jacobi
/// raises the energy of this matrix (ρ(D⁻¹A) = 3.7 > 2); the ℓ1 and the
/// coloured sweeps must not.
TEST(ProcessorBlockGaussSeidel, TheL1DiagonalAndTheColouredOrderKeepAStronglyCoupledSweepADescent) {
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  const PetscInt N = 4, first = N * rank / ranks, end = N * (rank + 1) / ranks, n = end - first;
  Handle<Mat> A;
  CMG_PETSC_CALL(MatCreateAIJ(MPI_COMM_WORLD, n, n, N, N, N, nullptr, N, nullptr, A.out()));
  CMG_PETSC_CALL(MatSetType(A, MATMPIAIJ));
  CMG_PETSC_CALL(MatMPIAIJSetPreallocation(A, N, nullptr, N, nullptr));
  for (PetscInt i = first; i < end; ++i)
    for (PetscInt j = 0; j < N; ++j) CMG_PETSC_CALL(MatSetValue(A, i, j, i == j ? 1.0 : 0.9, INSERT_VALUES));
  CMG_PETSC_CALL(MatAssemblyBegin(A, MAT_FINAL_ASSEMBLY));
  CMG_PETSC_CALL(MatAssemblyEnd(A, MAT_FINAL_ASSEMBLY));
  constexpr double inf = std::numeric_limits<double>::infinity();
  const RankCoupling couplings[3] = {RankCoupling::hybrid, RankCoupling::l1, RankCoupling::coloured};
  int rises[3] = {0, 0, 0};
  for (int c = 0; c < 3; ++c) {
    ProcessorBlockGaussSeidel gs(A, std::vector<double>(n, -inf), std::vector<double>(n, inf), couplings[c]);
    Handle<Vec> x, b;
    CMG_PETSC_CALL(MatCreateVecs(A, x.out(), b.out()));
    CMG_PETSC_CALL(VecSet(x, 1.0));
    CMG_PETSC_CALL(VecSet(b, 0.0));
    double J = energy(A, b, x);
    for (int k = 0; k < 20; ++k) {
      gs.sweep(x, b, k % 2 == 0 ? SweepOrder::forward : SweepOrder::backward);
      const double J_new = energy(A, b, x);
      rises[c] += J_new > J * (1 + 1e-14) + 1e-300;
      J = J_new;
    }
  }
  EXPECT_EQ(rises[1], 0);
  EXPECT_EQ(rises[2], 0);
  if (ranks > 1) {
    EXPECT_GT(rises[0], 0);  // the test can see a rise
  }
}

}  // namespace
}  // namespace cmg::parallel
