// The truncated Galerkin hierarchy's update by changed rows (the first
// coarse matrix corrected by the contributions of the rows whose drop flag
// flipped) against the full product P̂ᵀAP̂ of a fresh hierarchy with the same
// dropped rows, on every rank count the test is started with: through a
// sequence of drop sets that move, grow and shrink (coarse dofs dying and
// coming back to life), every coarse matrix, prolongation and dead set
// agrees — the matrices to round-off.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "mpi/box_problems.hh"
#include "parallel/distributed_galerkin.hh"

namespace cmg::parallel {
namespace {

using test::Problem;

/// ‖X − Y‖_F / ‖Y‖_F (collective).
double relative_difference(Mat X, Mat Y) {
  Handle<Mat> D;
  CMG_PETSC_CALL(MatDuplicate(X, MAT_COPY_VALUES, D.out()));
  CMG_PETSC_CALL(MatAXPY(D, -1.0, Y, DIFFERENT_NONZERO_PATTERN));
  PetscReal d = 0, y = 0;
  CMG_PETSC_CALL(MatNorm(D, NORM_FROBENIUS, &d));
  CMG_PETSC_CALL(MatNorm(Y, NORM_FROBENIUS, &y));
  return d / y;
}

long global_count(const std::vector<char>& flags) {
  long n = 0, total = 0;
  for (char f : flags) n += f;
  MPI_Allreduce(&n, &total, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  return total;
}

class DistributedGalerkinTest : public ::testing::TestWithParam<Problem> {};

TEST_P(DistributedGalerkinTest, TheUpdateByChangedRowsEqualsTheProduct) {
  const Problem p = GetParam();
  const auto dp = test::distributed_problem(p);
  const DistributedLinearSystem& sys = dp->system;
  const DistributedLevel& fine = dp->hierarchy.finest();
  const int d = sys.block_size;
  DistributedGalerkinHierarchy updated(dp->hierarchy, sys);
  const int L = updated.n_levels() - 1;
  ASSERT_GE(L, 2);

  // Drop sets: the fixed dofs and the dofs of the nodes in a disk (in x, y)
  // that moves, grows, shrinks and vanishes; each step flips at most about 3 %
  // of the rows (below the 5 % where the update would multiply out instead).
  struct Disk {
    double x, y, r;
  };
  const Disk disks[] = {{0.5, 0.5, 0.1}, {0.55, 0.5, 0.1}, {0.55, 0.52, 0.12}, {0.55, 0.52, 0.08}, {0.55, 0.52, 0.0}};
  long dead_seen = 0;
  for (const Disk& disk : disks) {
    std::vector<char> drop = sys.fixed;
    for (std::size_t i = 0; i < drop.size(); ++i) {
      const grid::Point& x = fine.mesh.nodes[i / d];
      drop[i] = drop[i] || std::hypot(x[0] - disk.x, x[1] - disk.y) < disk.r;
    }
    updated.update(drop, false);
    DistributedGalerkinHierarchy product(dp->hierarchy, sys);
    product.update(drop, true);
    for (int l = 0; l < L; ++l) {
      EXPECT_LT(relative_difference(updated.matrix(l), product.matrix(l)), 1e-13) << "level " << l;
      EXPECT_EQ(updated.dead(l), product.dead(l)) << "level " << l;
      EXPECT_EQ(relative_difference(updated.prolongation(l + 1), product.prolongation(l + 1)), 0.0) << "level " << l;
    }
    dead_seen += global_count(updated.dead(L - 1));
  }
  // Every step took the update by changed rows, and coarse dofs died on the
  // way (the disks cover whole coarse supports).
  EXPECT_EQ(updated.incremental_updates(), 5);
  EXPECT_GT(dead_seen, 0);
  if (dp->hierarchy.rank() == 0)
    std::printf("%s on %d ranks: %d updates by changed rows, %ld dead coarse dofs over the steps\n", p.name.c_str(),
                dp->hierarchy.n_ranks(), updated.incremental_updates(), dead_seen);
}

INSTANTIATE_TEST_SUITE_P(Problems, DistributedGalerkinTest,
                         ::testing::Values(Problem{"membrane_tri3", grid::CellType::tri3, 4, 4, false},
                                           Problem{"membrane_quad4", grid::CellType::quad4, 4, 4, false},
                                           Problem{"foundation_tet4", grid::CellType::tet4, 2, 3, true}),
                         [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace cmg::parallel
