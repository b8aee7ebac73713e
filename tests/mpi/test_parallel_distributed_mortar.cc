// The mortar coupling on distributed rows (parallel/distributed_mortar.hh)
// against the serial coupling of the whole mesh, on every rank count the
// test is started with: two non-matching blocks glued at y = 0.5 (hexahedra
// and tetrahedra, the slave rim kept or removed). Every serial multiplier
// node is one rank's row, with the serial D_pp, bound, normal and the same
// coupling weights (Σ|W_pk|, which a missing master face changes); and the
// distributed change passes the patch test: T⁻¹ u vanishes at the
// constrained slave dofs for a linear u, and T T⁻¹ = I.
#include <gtest/gtest.h>

#include <cmath>

#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"
#include "mpi/parallel_test_support.hh"
#include "parallel/distributed_mortar.hh"
#include "transfer/mortar_coupling.hh"

namespace cmg::parallel {
namespace {

struct MortarCase {
  const char* name;
  int recombine;  // 1: hexahedra, 0: tetrahedra
  transfer::SurfaceBoundary boundary;
};

class DistributedMortarTest : public ::testing::TestWithParam<MortarCase> {};

long global_sum(long n) {
  long total = 0;
  MPI_Allreduce(&n, &total, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
  return total;
}

/// A linear field u(x) = a + Bx (d = 3 components).
std::array<double, 3> linear(const grid::Point& x) {
  return {0.1 + 0.3 * x[0] - 0.2 * x[1] + 0.5 * x[2], -0.4 + 0.7 * x[0] + 0.1 * x[1] - 0.3 * x[2],
          0.2 - 0.6 * x[0] + 0.4 * x[1] + 0.2 * x[2]};
}

TEST_P(DistributedMortarTest, RowsAreTheSerialCouplingAndPassThePatchTest) {
  const MortarCase c = GetParam();
  grid::MeshReadOptions ro;
  ro.parameters = {{"N", 3}, {"M", 5}, {"recombine", c.recombine}};
  const grid::LoadedMesh loaded = grid::load_mesh(CONTACTMG_DATA_DIR "/glued_blocks_3d.geo", ro);
  const int refinements = 1;
  const grid::GridHierarchy serial(loaded.mesh, refinements, loaded.projector.get());
  const DistributedGridHierarchy h(MPI_COMM_WORLD, loaded.mesh, refinements, loaded.projector.get());
  const int level = h.n_levels() - 1;
  const DistributedLevel& lev = h.level(level);
  const grid::Mesh& s = serial.level(refinements);

  transfer::MortarOptions mo;
  mo.boundary = c.boundary;
  const contact::PairOptions pair("upper_interface", "lower_interface", true, mo);
  const transfer::MortarCoupling sc(s, {pair.slave}, s, {pair.master}, mo);
  const DistributedPairRows rows = couple_pair(h, level, pair);

  long serial_rows = 0;
  for (char m : sc.has_multiplier()) serial_rows += m;
  ASSERT_GT(serial_rows, 0);
  EXPECT_EQ(global_sum(static_cast<long>(rows.nodes.size())), serial_rows);
  EXPECT_NEAR(rows.overlap_area, sc.overlap_area(), 1e-12 * sc.overlap_area());

  // Rows matched with the serial slave surface's nodes by their place (the
  // two bodies' surfaces have nodes at the same places: match slave only).
  std::vector<grid::Point> at;
  for (int v : rows.nodes) at.push_back(lev.mesh.nodes[v]);
  const std::vector<int> slave_of_row = test::match_nodes(at, sc.slave().x);
  for (std::size_t r = 0; r < rows.nodes.size(); ++r) {
    const int p = slave_of_row[r];
    ASSERT_TRUE(sc.has_multiplier()[p]);
    const double dpp = sc.d_diagonal()[p];
    EXPECT_NEAR(rows.area[r], dpp, 1e-13 * dpp);
    EXPECT_NEAR(rows.bound[r], sc.weighted_gap()[p] / dpp, 1e-13);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(rows.normals[r][k], sc.normals()[p][k], 1e-13);
    double serial_weight = 0.0, weight = 0.0, sum = 0.0;
    for (transfer::Matrix::InnerIterator it(sc.M(), p); it; ++it) serial_weight += std::fabs(it.value()) / dpp;
    for (transfer::Matrix::InnerIterator it(sc.D(), p); it; ++it)
      if (it.col() != p) serial_weight += std::fabs(it.value()) / dpp;
    for (const auto& [g, w] : rows.weights[r]) weight += std::fabs(w), sum += w;
    EXPECT_NEAR(weight, serial_weight, 1e-12) << "row of global node " << lev.node_global[rows.nodes[r]];
    EXPECT_NEAR(sum, 1.0, 1e-12);  // Σ_k M_pk = Σ_q D_pq: the rows of W sum to one
  }

  // Patch test of the distributed change.
  const int d = 3;
  const DistributedBasisChange ch = basis_change(h, level, d, {&rows});
  Handle<Vec> u, ut, back;
  CMG_PETSC_CALL(MatCreateVecs(ch.F, u.out(), ut.out()));
  CMG_PETSC_CALL(VecDuplicate(u, back.out()));
  PetscScalar* ua = nullptr;
  CMG_PETSC_CALL(VecGetArray(u, &ua));
  for (int v = 0; v < lev.n_owned_nodes; ++v) {
    const std::array<double, 3> f = linear(lev.mesh.nodes[v]);
    for (int j = 0; j < d; ++j) ua[v * d + j] = f[j];
  }
  CMG_PETSC_CALL(VecRestoreArray(u, &ua));
  CMG_PETSC_CALL(MatMultAdd(ch.F_inverse, u, u, ut));  // T⁻¹ u
  CMG_PETSC_CALL(MatMultAdd(ch.F, ut, ut, back));      // T T⁻¹ u
  const PetscScalar* ta = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(ut, &ta));
  double worst = 0.0;
  for (int v : rows.nodes)
    for (int j = 0; j < d; ++j) worst = std::max(worst, std::fabs(ta[v * d + j]));
  CMG_PETSC_CALL(VecRestoreArrayRead(ut, &ta));
  double all_worst = 0.0;
  MPI_Allreduce(&worst, &all_worst, 1, MPI_DOUBLE, MPI_MAX, MPI_COMM_WORLD);
  EXPECT_LT(all_worst, 1e-12);
  CMG_PETSC_CALL(VecAXPY(back, -1.0, u));
  PetscReal off = 0.0, norm = 0.0;
  CMG_PETSC_CALL(VecNorm(back, NORM_INFINITY, &off));
  CMG_PETSC_CALL(VecNorm(u, NORM_INFINITY, &norm));
  EXPECT_LT(off, 1e-13 * norm);
}

INSTANTIATE_TEST_SUITE_P(Interfaces, DistributedMortarTest,
                         ::testing::Values(MortarCase{"hex8_rim_kept", 1, transfer::SurfaceBoundary::keep},
                                           MortarCase{"hex8_rim_removed", 1, transfer::SurfaceBoundary::remove},
                                           MortarCase{"tet4_rim_removed", 0, transfer::SurfaceBoundary::remove}),
                         [](const ::testing::TestParamInfo<MortarCase>& info) { return std::string(info.param.name); });

}  // namespace
}  // namespace cmg::parallel
