// Speed measurements (disabled by default; they are not correctness tests):
//   test_solver_benchmark --gtest_also_run_disabled_tests [--gtest_filter=*Galerkin*]
// Size: environment variable CMG_BENCH_DOFS (default 1e6 dofs of 3D P1
// elasticity, block size 3, ~45 nonzeros per row).
#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>

#include "solver/galerkin.hh"
#include "solver/gauss_seidel.hh"
#include "solver/operator.hh"
#include "test_solver_problems.hh"

namespace cmg::solver {
namespace {

using namespace testing;
using Clock = std::chrono::steady_clock;

double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Fine grid with an odd number of nodes per direction, 3·n³ ≈ target dofs.
int fine_nodes_per_direction() {
  const char* env = std::getenv("CMG_BENCH_DOFS");
  const double dofs = env ? std::atof(env) : 1e6;
  int n = static_cast<int>(std::cbrt(dofs / 3.0) + 0.5);
  if (n % 2 == 0) ++n;
  return std::max(n, 5);
}

TEST(Benchmark, DISABLED_GalerkinVsEigen3dElasticity) {
  const int n = fine_nodes_per_direction();
  auto t0 = Clock::now();
  const Matrix A = assemble(Grid{3, n}, Pde::elasticity);
  const Matrix P = expand_blocks(prolongation_nodes(3, (n + 1) / 2), 3);
  std::printf("3D elasticity: %ld dofs, %.1f nnz/row, coarse %ld dofs (assembly %.2f s)\n", static_cast<long>(A.rows()),
              double(A.nonZeros()) / A.rows(), static_cast<long>(P.cols()), since(t0));

  t0 = Clock::now();
  GalerkinProduct gp(P, A);
  const double t_full = since(t0);
  t0 = Clock::now();
  gp.update(A);
  const double t_numeric = since(t0);
  std::vector<int> rows;
  for (int I = 0; I < gp.result().rows(); I += 100) rows.push_back(I);
  t0 = Clock::now();
  gp.update_rows(A, rows);
  const double t_rows = since(t0);
  std::printf("GalerkinProduct: symbolic+numeric %.3f s, numeric only %.3f s, 1%% of rows %.4f s\n", t_full, t_numeric,
              t_rows);

  t0 = Clock::now();
  Matrix E = Matrix(P.transpose()) * A * P;
  const double t_eigen = since(t0);
  std::printf("Eigen P^T*A*P: %.3f s  (speed-up %.1fx)\n", t_eigen, t_eigen / t_full);
  E -= gp.result();
  double err = 0.0;
  for (long k = 0; k < E.nonZeros(); ++k) err = std::max(err, std::abs(E.valuePtr()[k]));
  EXPECT_LT(err, 1e-10);
}

// Best of several repetitions (the machine is shared).
template <class F>
double best_time(int reps, F&& f) {
  double best = 1e300;
  for (int r = 0; r < reps; ++r) {
    const auto t0 = Clock::now();
    f();
    best = std::min(best, since(t0));
  }
  return best;
}

TEST(Benchmark, DISABLED_GaussSeidelSweepVsMatvec) {
  const int n = fine_nodes_per_direction();
  const Grid g{3, n};
  const DofMask fixed = face_x0(g, 3);
  const Matrix A = identity_rows_cols(assemble(g, Pde::elasticity), fixed);
  const Vector b = random_vector(A.rows(), 1);
  Vector x = Vector::Zero(A.rows()), y;
  const BlockDiagonal D3(A, 3, &fixed), D1(A, 1, &fixed);
  const int reps = 7;
  const double t_mv = best_time(reps, [&] { multiply(A, b, y); });
  const double t_eigen = best_time(reps, [&] { y.noalias() = A * b; });
  const double t_gs3 =
      best_time(reps, [&] { block_gauss_seidel_sweep<3>(A, b, x, D3, &fixed, SweepDirection::forward); });
  const double t_gs3_nomask =
      best_time(reps, [&] { block_gauss_seidel_sweep<3>(A, b, x, D3, nullptr, SweepDirection::forward); });
  const double t_gs1 =
      best_time(reps, [&] { block_gauss_seidel_sweep<1>(A, b, x, D1, &fixed, SweepDirection::forward); });
  const double t_sym =
      best_time(reps, [&] { block_gauss_seidel_sweep<3>(A, b, x, D3, &fixed, SweepDirection::symmetric); });
  std::printf(
      "%ld dofs, %.1f nnz/row: matvec %.4f s (Eigen %.4f s); forward GS sweep: block-3 %.4f s "
      "(%.2fx matvec), without mask %.4f s, scalar %.4f s; symmetric block-3 %.4f s\n",
      static_cast<long>(A.rows()), double(A.nonZeros()) / A.rows(), t_mv, t_eigen, t_gs3, t_gs3 / t_mv, t_gs3_nomask,
      t_gs1, t_sym);
  EXPECT_TRUE(x.allFinite());
}

}  // namespace
}  // namespace cmg::solver
