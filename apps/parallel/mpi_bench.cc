// contactmg-mpi-bench: the parallel pipeline timed phase by phase, for
// strong-scaling figures (mpiexec -n 1, 2, ... side by side) and for the
// comparison of a 1-rank MPI run with the serial code on the same problem
// (--serial, one rank: the same problem through grid::GridHierarchy and
// solver::solve_linear / the serial TNNMG).
//
//   mpiexec -n 2 contactmg-mpi-bench --mesh data/cube.geo --levels 4
//   mpiexec -n 1 contactmg-mpi-bench --mesh data/cube.geo --levels 4 --serial
//
// Problems: "elasticity" (data/cube.toml's: clamped at x = 0, a traction
// (0, 0, −10) at x = 1, E = 210e3, ν = 0.3) and "foundation" (E = 1, ν = 0.3,
// the top face moved down by 0.1 onto a curved rigid foundation below z = 0:
// u_z ≥ −(0.02 + 0.2 r²) on the bottom face; solved by TNNMG).
// Times are the slowest rank's, in seconds.
#include <fmt/format.h>
#include <mpi.h>
#include <petscsys.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cmath>
#include <limits>

#include "contact/assembly.hh"
#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"
#include "parallel/distributed_multigrid.hh"
#include "parallel/distributed_tnnmg.hh"
#include "parallel/petsc_handle.hh"
#include "solver/block_structure.hh"
#include "solver/box_solver.hh"
#include "solver/linear_solver.hh"

namespace {

using namespace cmg;
constexpr double inf = std::numeric_limits<double>::infinity();

contact::LinearSystem assemble(const std::string& problem, const grid::Mesh& mesh) {
  contact::LinearElasticMaterial mat;
  mat.poisson = 0.3;
  std::vector<contact::BoundaryCondition> bcs(1);
  if (problem == "elasticity") {
    mat.young = 210e3;
    bcs[0].boundary = "left";
    bcs[0].value = {contact::Expression(0.0), contact::Expression(0.0), contact::Expression(0.0)};
    bcs.emplace_back();
    bcs[1].boundary = "right";
    bcs[1].kind = contact::BoundaryCondition::Kind::neumann;
    bcs[1].value = {contact::Expression(0.0), contact::Expression(0.0), contact::Expression(-10.0)};
  } else {
    mat.young = 1.0;
    bcs[0].boundary = "top";
    bcs[0].value = {contact::Expression(0.0), contact::Expression(0.0), contact::Expression(-0.1)};
  }
  return contact::assemble_elasticity(mesh, {{mesh.material_names.begin()->second, mat}},
                                      contact::VectorExpression{0.0, 0.0, 0.0}, bcs);
}

/// Lower bound of dof k at a node at x (foundation: u_z on the bottom face).
double lower_bound(const grid::Point& x, int k) {
  const double r2 = (x[0] - 0.5) * (x[0] - 0.5) + (x[1] - 0.5) * (x[1] - 0.5);
  return k == 2 && std::abs(x[2]) < 1e-12 ? -(0.02 + 0.2 * r2) : -inf;
}

double slowest(double t) {
  double out = t;
  MPI_Allreduce(&t, &out, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  return out;
}

/// The phases of one run (times in seconds, the slowest rank's).
struct Phases {
  double hierarchy = 0, assembly = 0, distribute = 0, setup = 0, solve = 0;
  int iterations = 0;
  long dofs = 0, owned_min = 0, owned_max = 0;
};

/// The serial code on the same problem: GridHierarchy, solve_linear / TNNMG.
Phases run_serial(const grid::LoadedMesh& loaded, const std::string& problem, int levels) {
  const int d = 3;
  const bool contact = problem == "foundation";
  Phases ph;
  double t = 0;
  t = MPI_Wtime();
  const grid::GridHierarchy h(loaded.mesh, levels, loaded.projector.get());
  ph.hierarchy = MPI_Wtime() - t;
  t = MPI_Wtime();
  const contact::LinearSystem s = assemble(problem, h.finest());
  ph.assembly = MPI_Wtime() - t;
  ph.dofs = ph.owned_min = ph.owned_max = s.b.size();
  std::vector<solver::Matrix> Ps;
  for (int l = 1; l < h.n_levels(); ++l) Ps.push_back(solver::expand_blocks(h.prolongation(l), d));
  solver::Vector x = s.dirichlet_values;
  if (!contact) {
    solver::LinearSolveOptions lo;
    const solver::LinearSolveOutcome out = solver::solve_linear("mg-cg", s.A, s.b, s.fixed, Ps, d, x, lo);
    ph.setup = out.setup_seconds;
    ph.solve = out.solve_seconds;
    ph.iterations = out.result.iterations;
  } else {
    solver::Vector lo(s.b.size()), hi(s.b.size());
    for (long i = 0; i < s.b.size(); ++i) {
      lo[i] = s.fixed[i] ? s.dirichlet_values[i] : lower_bound(h.finest().nodes[i / d], static_cast<int>(i % d));
      hi[i] = s.fixed[i] ? s.dirichlet_values[i] : inf;
    }
    t = MPI_Wtime();
    const solver::BoxConstrainedProblem bp(s.A, s.b, lo, hi, d);
    auto tnnmg = solver::make_box_solver("tnnmg", bp, Ps);
    ph.setup = MPI_Wtime() - t;
    t = MPI_Wtime();
    x.setZero();
    solver::BoxLoopOptions bo;
    ph.iterations = tnnmg->solve(x, bo).iterations;
    ph.solve = MPI_Wtime() - t;
  }
  return ph;
}

/// The parallel pipeline: DistributedGridHierarchy, distribute, the solver.
Phases run_distributed(const grid::LoadedMesh& loaded, const std::string& problem, int levels, int rank) {
  const int d = 3;
  const bool contact = problem == "foundation";
  Phases ph;
  double t = 0;
  t = MPI_Wtime();
  const parallel::DistributedGridHierarchy h(MPI_COMM_WORLD, loaded.mesh, levels, loaded.projector.get());
  ph.hierarchy = slowest(MPI_Wtime() - t);
  t = MPI_Wtime();
  contact::LinearSystem local = assemble(problem, h.finest().mesh);
  ph.assembly = slowest(MPI_Wtime() - t);
  t = MPI_Wtime();
  const parallel::DistributedLinearSystem sys = parallel::distribute(h, h.n_levels() - 1, local);
  contact::LinearSystem().swap(local);  // PETSc holds the rows now
  ph.distribute = slowest(MPI_Wtime() - t);
  ph.dofs = h.finest().n_global_nodes * d;
  const long owned = static_cast<long>(h.finest().n_owned_nodes) * d;
  MPI_Allreduce(&owned, &ph.owned_min, 1, MPI_LONG, MPI_MIN, MPI_COMM_WORLD);
  MPI_Allreduce(&owned, &ph.owned_max, 1, MPI_LONG, MPI_MAX, MPI_COMM_WORLD);
  parallel::Handle<Vec> x;
  CMG_PETSC_CALL(VecDuplicate(sys.b, x.out()));
  CMG_PETSC_CALL(VecCopy(sys.b, x));  // fixed dofs: their values
  PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArray(x, &a));
  for (long i = 0; i < owned; ++i)
    if (!sys.fixed[i]) a[i] = 0.0;
  CMG_PETSC_CALL(VecRestoreArray(x, &a));
  if (!contact) {
    t = MPI_Wtime();
    const parallel::DistributedMultigridSolver mg(h, sys);
    ph.setup = slowest(MPI_Wtime() - t);
    const parallel::DistributedSolveResult r = mg.solve(x);
    ph.solve = slowest(r.solve_seconds);
    ph.iterations = r.iterations;
  } else {
    std::vector<double> lo(owned), hi(owned);
    CMG_PETSC_CALL(VecGetArray(x, &a));
    for (long i = 0; i < owned; ++i) {
      lo[i] = sys.fixed[i] ? a[i] : lower_bound(h.finest().mesh.nodes[i / d], static_cast<int>(i % d));
      hi[i] = sys.fixed[i] ? a[i] : inf;
    }
    CMG_PETSC_CALL(VecRestoreArray(x, &a));
    t = MPI_Wtime();
    parallel::DistributedTnnmg tnnmg(h, sys, lo, hi);
    ph.setup = slowest(MPI_Wtime() - t);
    t = MPI_Wtime();
    const parallel::DistributedTnnmgResult r = tnnmg.solve(x);
    ph.solve = slowest(MPI_Wtime() - t);
    ph.iterations = r.iterations;
    if (rank == 0)
      fmt::print(
          "  tnnmg phases (rank 0): smoothing {:.2f} s, truncation + hierarchy {:.2f} s, linear {:.2f} s, "
          "line search {:.2f} s\n",
          r.smoothing_seconds, r.truncation_seconds, r.linear_seconds, r.line_search_seconds);
  }

  return ph;
}

int run(int argc, char** argv) {
  CLI::App app{"contactmg-mpi-bench: the parallel pipeline, phase by phase"};
  std::string mesh_file = CONTACTMG_DATA_DIR "/cube.geo", problem = "elasticity";
  int levels = 3;
  bool serial = false;
  app.add_option("--mesh", mesh_file, "coarse mesh (.geo or .msh, 3D, tet4 or hex8)");
  app.add_option("--levels", levels, "refinements of the coarse mesh");
  app.add_option("--problem", problem, "elasticity | foundation")->check(CLI::IsMember({"elasticity", "foundation"}));
  app.add_flag("--serial", serial, "run the serial code instead (one rank only)");
  CLI11_PARSE(app, argc, argv);
  int rank = 0, ranks = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks);
  if (serial && ranks != 1) throw std::invalid_argument("--serial runs on one rank");

  const double t = MPI_Wtime();
  const grid::LoadedMesh loaded = grid::load_mesh(mesh_file);
  const double t_load = slowest(MPI_Wtime() - t);
  if (loaded.mesh.dim != 3) throw std::invalid_argument(mesh_file + ": the benchmark problems are 3D");
  const double t_total0 = MPI_Wtime();
  const Phases ph = serial ? run_serial(loaded, problem, levels) : run_distributed(loaded, problem, levels, rank);
  const double t_total = slowest(MPI_Wtime() - t_total0);
  if (rank == 0)
    fmt::print(
        "{} {} on {} rank(s): {} dofs (owned {}..{} per rank), level {}\n"
        "  mesh load {:.2f} s | hierarchy {:.2f} s | assembly {:.2f} s | distribute {:.2f} s | solver setup {:.2f} s "
        "| solve {:.2f} s ({} iterations) | total after load {:.2f} s\n",
        serial ? "serial" : "mpi", problem, ranks, ph.dofs, ph.owned_min, ph.owned_max, levels, t_load, ph.hierarchy,
        ph.assembly, ph.distribute, ph.setup, ph.solve, ph.iterations, t_total);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (!cmg::parallel::initialize_petsc(argv[0])) return 1;
  int status = 0;
  try {
    status = run(argc, argv);
  } catch (const std::exception& e) {
    fmt::print(stderr, "contactmg-mpi-bench: {}\n", e.what());
    status = 1;
  }
  // One failing rank must end the run, not leave the others waiting.
  if (status != 0) MPI_Abort(MPI_COMM_WORLD, status);
  PetscFinalize();
  return status;
}
