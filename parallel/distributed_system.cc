#include "parallel/distributed_system.hh"

#include <fmt/format.h>

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace cmg::parallel {
void GlobalRows::add_row(std::vector<std::pair<PetscInt, PetscScalar>>& entries) {
  std::sort(entries.begin(), entries.end());
  for (std::size_t i = 0; i < entries.size(); ++i) {
    if (i > 0 && entries[i].first == entries[i - 1].first) {
      value.back() += entries[i].second;
      continue;
    }
    column.push_back(entries[i].first);
    value.push_back(entries[i].second);
  }
  start.push_back(static_cast<PetscInt>(column.size()));
  entries.clear();
}

Handle<Mat> make_matrix(MPI_Comm comm, PetscInt local_rows, PetscInt local_cols, PetscInt rows, PetscInt cols,
                        int block_size, const GlobalRows& csr) {
  Handle<Mat> M;
  CMG_PETSC_CALL(MatCreate(comm, M.out()));
  CMG_PETSC_CALL(MatSetSizes(M, local_rows, local_cols, rows, cols));
  CMG_PETSC_CALL(MatSetType(M, MATMPIAIJ));
  if (block_size > 1 && rows == cols) CMG_PETSC_CALL(MatSetBlockSize(M, block_size));
  CMG_PETSC_CALL(MatMPIAIJSetPreallocationCSR(M, csr.start.data(), csr.column.data(), csr.value.data()));
  return M;
}

DistributedLinearSystem distribute(const DistributedGridHierarchy& h, int level, const contact::LinearSystem& local) {
  const DistributedLevel& lev = h.level(level);
  const int d = local.block_size;
  if (local.A.rows() != static_cast<long>(lev.mesh.n_nodes()) * d || local.b.size() != local.A.rows())
    throw std::invalid_argument(
        fmt::format("distribute: a system of {} rows on a local mesh of {} nodes, block size {}", local.A.rows(),
                    lev.mesh.n_nodes(), d));
  const PetscInt owned = static_cast<PetscInt>(lev.n_owned_nodes) * d;
  const PetscInt global = static_cast<PetscInt>(lev.n_global_nodes) * d;
  // Owned dofs come first locally, in global order, so the owned columns of
  // a row stay sorted; the copies' columns are sorted per row.
  DistributedLinearSystem sys;
  DistributedLinearSystem::SplitRows& a = sys.storage;
  const long nnz = owned > 0 ? local.A.outerIndexPtr()[owned] : 0;
  a.start.reserve(owned + 1);
  a.off_start.reserve(owned + 1);
  a.column.reserve(nnz);
  a.value.reserve(nnz);
  a.start.push_back(0);
  a.off_start.push_back(0);
  std::vector<std::pair<PetscInt, PetscScalar>> off;
  for (PetscInt i = 0; i < owned; ++i) {  // owned nodes are the first local ones
    for (solver::Matrix::InnerIterator it(local.A, static_cast<int>(i)); it; ++it)
      if (it.col() < owned) {
        a.column.push_back(static_cast<PetscInt>(it.col()));
        a.value.push_back(it.value());
      } else {
        off.emplace_back(static_cast<PetscInt>(lev.node_global[it.col() / d] * d + it.col() % d), it.value());
      }
    std::sort(off.begin(), off.end());
    for (const auto& [c, v] : off) {
      a.off_column.push_back(c);
      a.off_value.push_back(v);
    }
    off.clear();
    a.start.push_back(static_cast<PetscInt>(a.column.size()));
    a.off_start.push_back(static_cast<PetscInt>(a.off_column.size()));
  }
  // PETSc reads the off-rank arrays at index 0 even when they are empty.
  a.off_column.push_back(0);
  a.off_value.push_back(0.0);
  sys.block_size = d;
  CMG_PETSC_CALL(MatCreateMPIAIJWithSplitArrays(h.comm(), owned, owned, global, global, a.start.data(), a.column.data(),
                                                a.value.data(), a.off_start.data(), a.off_column.data(),
                                                a.off_value.data(), sys.A.out()));
  CMG_PETSC_CALL(VecCreateMPI(h.comm(), owned, global, sys.b.out()));
  CMG_PETSC_CALL(VecSetBlockSize(sys.b, d));
  PetscScalar* b = nullptr;
  CMG_PETSC_CALL(VecGetArray(sys.b, &b));
  std::copy_n(local.b.data(), owned, b);
  CMG_PETSC_CALL(VecRestoreArray(sys.b, &b));
  sys.fixed.assign(local.fixed.begin(), local.fixed.begin() + owned);
  sys.energy_offset = local.energy_offset;
  return sys;
}

Handle<Mat> distributed_prolongation(const DistributedGridHierarchy& h, int l, int block_size,
                                     const std::vector<char>* drop_rows, const std::vector<double>* frames) {
  if (l < 1 || l >= h.n_levels()) throw std::out_of_range("distributed_prolongation: no prolongation into this level");
  const DistributedLevel& fine = h.level(l);
  const DistributedLevel& coarse = h.level(l - 1);
  const int d = block_size;
  GlobalRows csr;
  std::vector<std::pair<PetscInt, PetscScalar>> row;
  const bool rotated = frames && !frames->empty();
  if (rotated && frames->size() != static_cast<std::size_t>(fine.n_owned_nodes) * 9)
    throw std::invalid_argument("distributed_prolongation: not one frame per owned node");
  for (int v = 0; v < fine.n_owned_nodes; ++v)
    for (int k = 0; k < d; ++k) {
      // Row (v, k) of QᵀP: Σ_b Q[b][k] P(v, c) at coarse dof (c, b).
      if (!(drop_rows && (*drop_rows)[static_cast<std::size_t>(v) * d + k]))
        for (grid::NodeMatrix::InnerIterator it(fine.prolongation, v); it; ++it) {
          const long c = coarse.node_global[it.col()];
          if (!rotated) {
            row.emplace_back(static_cast<PetscInt>(c * d + k), it.value());
            continue;
          }
          const double* Q = frames->data() + static_cast<std::size_t>(v) * 9;
          for (int b = 0; b < d; ++b)
            if (Q[3 * b + k] != 0.0) row.emplace_back(static_cast<PetscInt>(c * d + b), Q[3 * b + k] * it.value());
        }
      csr.add_row(row);
    }
  return make_matrix(h.comm(), static_cast<PetscInt>(fine.n_owned_nodes) * d,
                     static_cast<PetscInt>(coarse.n_owned_nodes) * d, static_cast<PetscInt>(fine.n_global_nodes) * d,
                     static_cast<PetscInt>(coarse.n_global_nodes) * d, d, csr);
}

Handle<Mat> solver_prolongation(const DistributedGridHierarchy& h, const DistributedLinearSystem& system, int level,
                                int l, const std::vector<char>* drop_rows) {
  if (!system.prolongations)
    return distributed_prolongation(h, l, system.block_size, drop_rows, l == level ? &system.frames : nullptr);
  Handle<Mat> P;
  CMG_PETSC_CALL(MatDuplicate(system.prolongations->at(l), MAT_COPY_VALUES, P.out()));
  if (drop_rows) {
    Handle<Vec> keep;
    CMG_PETSC_CALL(MatCreateVecs(P, nullptr, keep.out()));
    PetscScalar* k = nullptr;
    PetscInt n = 0;
    CMG_PETSC_CALL(VecGetLocalSize(keep, &n));
    if (static_cast<std::size_t>(n) != drop_rows->size())
      throw std::invalid_argument("solver_prolongation: not one flag per owned dof");
    CMG_PETSC_CALL(VecGetArray(keep, &k));
    for (PetscInt i = 0; i < n; ++i) k[i] = (*drop_rows)[i] ? 0.0 : 1.0;
    CMG_PETSC_CALL(VecRestoreArray(keep, &k));
    CMG_PETSC_CALL(MatDiagonalScale(P, keep, nullptr));
  }
  return P;
}

solver::Vector local_values(const DistributedLevel& level, int d, Vec x) {
  const long n = static_cast<long>(level.mesh.n_nodes()) * d;
  std::vector<PetscInt> global(n);
  for (long i = 0; i < n; ++i) global[i] = static_cast<PetscInt>(level.node_global[i / d] * d + i % d);
  Handle<IS> from;
  CMG_PETSC_CALL(
      ISCreateGeneral(PETSC_COMM_SELF, static_cast<PetscInt>(n), global.data(), PETSC_USE_POINTER, from.out()));
  solver::Vector out(n);
  Handle<Vec> local;
  CMG_PETSC_CALL(VecCreateSeqWithArray(PETSC_COMM_SELF, 1, static_cast<PetscInt>(n), out.data(), local.out()));
  Handle<VecScatter> scatter;
  CMG_PETSC_CALL(VecScatterCreate(x, from, local, nullptr, scatter.out()));
  CMG_PETSC_CALL(VecScatterBegin(scatter, x, local, INSERT_VALUES, SCATTER_FORWARD));
  CMG_PETSC_CALL(VecScatterEnd(scatter, x, local, INSERT_VALUES, SCATTER_FORWARD));
  return out;
}

std::vector<double> owned_values(Vec v) {
  PetscInt n = 0;
  CMG_PETSC_CALL(VecGetLocalSize(v, &n));
  const PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(v, &a));
  std::vector<double> out(a, a + n);
  CMG_PETSC_CALL(VecRestoreArrayRead(v, &a));
  return out;
}

}  // namespace cmg::parallel
