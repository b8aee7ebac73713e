// contact/: time of the elasticity assembly (pattern + element matrices +
// loads + Dirichlet elimination) against matrix-vector products with the
// assembled matrix, in one run — the requirement is assembly ≤ 50 matvecs.
//
// Size from CONTACTMG_BENCH_N (cubes per direction of a unit cube split into
// 6 n³ tet4; default 16 so that CTest stays quick). n = 69 gives 1.03e6 dofs:
//   CONTACTMG_BENCH_N=69 ./test_contact_benchmark
// CONTACTMG_BENCH_SHUFFLE=1 shuffles the cell order (as an unsorted mesh
// file would have it); CONTACTMG_BENCH_ASSERT=1 turns the ratio into a test
// failure (off by default: timings on shared machines are noisy).
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <numeric>
#include <random>

#include "contact/assembly.hh"
#include "test_contact_meshes.hh"

namespace cmg::contact {
namespace {

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

TEST(ContactBenchmark, ElasticityAssemblyAgainstMatvec) {
  const int n = env_int("CONTACTMG_BENCH_N", 16);
  const auto t0 = std::chrono::steady_clock::now();
  grid::Mesh m = test::structured_mesh(grid::CellType::tet4, n, 0.2);
  if (env_int("CONTACTMG_BENCH_SHUFFLE", 0)) {
    std::vector<int> order(m.n_cells());
    std::iota(order.begin(), order.end(), 0);
    std::shuffle(order.begin(), order.end(), std::mt19937(3));
    std::vector<int> cells(m.cells.size());
    for (int c = 0; c < m.n_cells(); ++c) std::copy_n(&m.cells[4 * order[c]], 4, &cells[4 * c]);
    m.cells.swap(cells);
  }
  const double t_mesh = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const std::vector<BoundaryCondition> bcs = {
      {"front", BoundaryCondition::Kind::dirichlet, {Expression(0.0), Expression(0.0), Expression(0.0)}},
      {"back", BoundaryCondition::Kind::neumann, {Expression(0.0), Expression(0.0), Expression(-0.1)}}};
  const AssemblyTiming t = time_elasticity_assembly(m, {{1, {1.0, 0.3}}}, {0.0, 0.0, -1.0}, bcs, 20);
  std::printf("tet4 n=%d: %d cells, %ld dofs, %ld nonzeros (mesh built in %.2f s)\n", n, m.n_cells(), t.n_dofs, t.nnz,
              t_mesh);
  std::printf("assembly %.3f s = pattern %.3f + stiffness %.3f + loads %.3f + dirichlet %.3f\n", t.total, t.pattern,
              t.stiffness, t.loads, t.dirichlet);
  std::printf("matvec %.4f s (mean of %d)  ->  assembly = %.1f matvecs\n", t.matvec, t.n_matvecs, t.total / t.matvec);
  if (env_int("CONTACTMG_BENCH_ASSERT", 0)) {
    EXPECT_LE(t.total, 50 * t.matvec);
  }
}

}  // namespace
}  // namespace cmg::contact
