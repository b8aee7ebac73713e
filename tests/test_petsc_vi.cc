// PETSc's VI Newton methods (petsc/petsc_vi.hh) against TNNMG: a 1D obstacle
// problem built by hand (through the BoxSolver interface, with Dirichlet
// ends and a multigrid hierarchy), and the membrane example through the
// whole `run` pipeline, on every level and with nested iteration.
// Only built when PETSc is found.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <vector>

#include "apps/json.hh"
#include "apps/parameters.hh"
#include "apps/run_command.hh"
#include "apps/solution_file.hh"
#include "petsc/petsc_vi.hh"
#include "solver/box_solver.hh"

namespace {

using cmg::solver::Matrix;
using cmg::solver::Vector;
namespace fs = std::filesystem;

class PetscVi : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { cmg::petsc::register_solvers(); }
};

/// max |x − y| / max |y|.
double relative_max_difference(const Vector& x, const Vector& y) {
  return (x - y).lpNorm<Eigen::Infinity>() / std::max(y.lpNorm<Eigen::Infinity>(), 1e-300);
}

/// Linear interpolation from n_c = 2^l + 1 to 2^{l+1} + 1 nodes.
Matrix prolongation_1d(int nc) {
  const int nf = 2 * (nc - 1) + 1;
  std::vector<Eigen::Triplet<double>> t;
  for (int i = 0; i < nf; ++i) {
    if (i % 2 == 0) {
      t.emplace_back(i, i / 2, 1.0);
    } else {
      t.emplace_back(i, i / 2, 0.5);
      t.emplace_back(i, i / 2 + 1, 0.5);
    }
  }
  Matrix p(nf, nc);
  p.setFromTriplets(t.begin(), t.end());
  return p;
}

struct Problem1d {
  Matrix A;
  Vector b, lo, hi;
  std::vector<Matrix> prolongations;
};

/// −u'' = −8 on (0, 1), u(0) = u(1) = 0, u ≥ ψ(x) = −0.5 + (x − 0.5)², and u ≤ 0.2
/// on the right quarter (both bounds active somewhere); 2^levels · 4 cells.
Problem1d obstacle_1d(int levels) {
  Problem1d p;
  int nc = 5;
  for (int l = 0; l < levels; ++l) {
    p.prolongations.push_back(prolongation_1d(nc));
    nc = 2 * (nc - 1) + 1;
  }
  const int n = nc;
  const double h = 1.0 / (n - 1);
  std::vector<Eigen::Triplet<double>> t;
  p.b = Vector::Constant(n, -8.0 * h);
  p.lo.resize(n);
  p.hi = Vector::Constant(n, std::numeric_limits<double>::infinity());
  for (int i = 0; i < n; ++i) {
    const double x = i * h;
    t.emplace_back(i, i, 2.0 / h);
    if (i > 0) t.emplace_back(i, i - 1, -1.0 / h);
    if (i + 1 < n) t.emplace_back(i, i + 1, -1.0 / h);
    p.lo[i] = -0.5 + (x - 0.5) * (x - 0.5);
    if (x > 0.75) p.hi[i] = -0.2;
  }
  p.A.resize(n, n);
  p.A.setFromTriplets(t.begin(), t.end());
  p.lo[0] = p.hi[0] = 0.0;
  p.lo[n - 1] = p.hi[n - 1] = 0.0;
  return p;
}

Vector solve_1d(const std::string& name, const Problem1d& p, double tolerance, Vector x) {
  cmg::solver::BoxConstrainedProblem bp(p.A, p.b, p.lo, p.hi);
  auto s = cmg::solver::make_box_solver(name, bp, p.prolongations);
  cmg::solver::BoxLoopOptions o;
  o.loop.tolerance = tolerance;
  o.loop.max_iterations = 200;
  o.loop.relative_to_iterate = true;
  const auto r = s->solve(x, o);
  EXPECT_TRUE(r.converged) << name << ": " << r.reason;
  EXPECT_GT(r.history.size(), 0u) << name;
  if (name.rfind("petsc", 0) == 0)
    for (const auto& rec : r.history) EXPECT_GE(rec.inner_iterations, 0) << name;
  return x;
}

TEST_F(PetscVi, Obstacle1dAgreesWithTnnmg) {
  const Problem1d p = obstacle_1d(5);  // 129 nodes, 6 levels
  const Vector start = Vector::Zero(p.b.size());
  const Vector ref = solve_1d("tnnmg", p, 1e-13, start);
  EXPECT_GT((ref - p.lo).cwiseAbs().minCoeff(), -1e-14);
  for (const char* name : {"petsc-rsls", "petsc-ssls"}) {
    const Vector x = solve_1d(name, p, 1e-12, start);
    EXPECT_LE(relative_max_difference(x, ref), 1e-8) << name;
    EXPECT_DOUBLE_EQ(x[0], 0.0) << name;
    EXPECT_LE((p.lo - x).maxCoeff(), 1e-14) << name;  // feasible
    EXPECT_LE((x - p.hi).maxCoeff(), 1e-14) << name;
  }
}

TEST_F(PetscVi, Obstacle1dNoHierarchy) {
  Problem1d p = obstacle_1d(0);  // one level: LU inside the Newton steps
  p.prolongations.clear();
  const Vector start = Vector::Zero(p.b.size());
  const Vector ref = solve_1d("tnnmg", p, 1e-13, start);
  for (const char* name : {"petsc-rsls", "petsc-ssls"}) {
    const Vector x = solve_1d(name, p, 1e-12, start);
    EXPECT_LE(relative_max_difference(x, ref), 1e-8) << name << "\n" << x.transpose() << "\n" << ref.transpose();
  }
}

/// `run` on the membrane example, levels 1..4, into a solution file.
std::map<int, Vector> run_membrane(const std::string& solver, bool nested) {
  // Per process: two build trees may run the tests at once.
  const fs::path dir = fs::temp_directory_path() / ("contactmg_test_petsc_vi_" + std::to_string(getpid()));
  fs::create_directories(dir);
  cmg::apps::RunOptions o;
  o.parameter_file = std::string(CONTACTMG_DATA_DIR) + "/membrane_obstacle.toml";
  o.overrides = {"solver.type=" + solver, "solver.tolerance=1e-12", "solver.levels=all",
                 "solver.first_level=1",  "mesh.levels=4",          "output.write=false"};
  if (nested) o.overrides.push_back("solver.nested=true");
  o.quiet = true;
  o.solutions_out = (dir / (solver + (nested ? "_nested" : "") + ".bin")).string();
  cmg::apps::Json report;
  EXPECT_EQ(cmg::apps::run_command(o, &report), 0) << solver;
  return cmg::apps::read_solutions(o.solutions_out);
}

TEST_F(PetscVi, MembraneAgreesWithTnnmg) {
  const auto ref = run_membrane("tnnmg", false);
  ASSERT_EQ(ref.size(), 4u);
  for (bool nested : {false, true})
    for (const char* name : {"petsc-rsls", "petsc-ssls"}) {
      const auto x = run_membrane(name, nested);
      ASSERT_EQ(x.size(), ref.size()) << name;
      for (const auto& [level, u] : ref) {
        ASSERT_EQ(x.at(level).size(), u.size());
        EXPECT_LE(relative_max_difference(x.at(level), u), 1e-8)
            << name << (nested ? " nested" : "") << " level " << level;
      }
    }
}

TEST_F(PetscVi, HdfOutputRefused) {
  cmg::apps::RunOptions o;
  o.parameter_file = std::string(CONTACTMG_DATA_DIR) + "/membrane_obstacle.toml";
  o.overrides = {"solver.type=petsc-rsls", "mesh.levels=1"};
  o.output_directory =
      (fs::temp_directory_path() / ("contactmg_test_petsc_vi_out_" + std::to_string(getpid()))).string();
  o.quiet = true;
  try {
    cmg::apps::run_command(o);
    FAIL() << "output.write = true was accepted";
  } catch (const cmg::apps::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output.write=false"), std::string::npos) << e.what();
  }
}

}  // namespace
