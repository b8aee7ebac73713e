#include "parallel/rank_colouring.hh"

#include <petscmat.h>

#include <algorithm>
#include <numeric>
#include <set>
#include <stdexcept>
#include <string>

namespace cmg::parallel {

RankColouredOrder::RankColouredOrder(Mat A, int block_size) {
  MPI_Comm comm = MPI_COMM_NULL;
  CMG_PETSC_CALL(PetscObjectGetComm(reinterpret_cast<PetscObject>(A), &comm));
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  Mat Ad, Ao;
  const PetscInt* colmap = nullptr;
  CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(A, &Ad, &Ao, &colmap));
  PetscInt n_rows = 0, n_ghosts = 0;
  CMG_PETSC_CALL(MatGetLocalSize(A, &n_rows, nullptr));
  CMG_PETSC_CALL(MatGetSize(Ao, nullptr, &n_ghosts));
  if (block_size < 1 || n_rows % block_size != 0)
    throw std::invalid_argument("RankColouredOrder: block size " + std::to_string(block_size) + " for " +
                                std::to_string(n_rows) + " owned rows");

  // Interior and interface blocks from the off-rank block's row lengths.
  const PetscInt* off_start = nullptr;
  const PetscInt* off_column = nullptr;
  PetscInt n = 0;
  PetscBool done = PETSC_FALSE;
  CMG_PETSC_CALL(MatGetRowIJ(Ao, 0, PETSC_FALSE, PETSC_FALSE, &n, &off_start, &off_column, &done));
  if (!done) throw std::runtime_error("RankColouredOrder: the matrix gives no CSR (not AIJ)");
  for (int blk = 0; blk < n_rows / block_size; ++blk) {
    bool coupled = false;
    for (int a = 0; a < block_size; ++a)
      coupled = coupled || off_start[blk * block_size + a + 1] > off_start[blk * block_size + a];
    (coupled ? interface_ : interior_).push_back(blk);
  }
  CMG_PETSC_CALL(MatRestoreRowIJ(Ao, 0, PETSC_FALSE, PETSC_FALSE, &n, &off_start, &off_column, &done));
  if (size == 1) return;

  // The neighbours: owners of the ghost columns.
  const PetscInt* ranges = nullptr;
  CMG_PETSC_CALL(MatGetOwnershipRangesColumn(A, &ranges));
  std::set<int> neighbours;
  for (PetscInt g = 0; g < n_ghosts; ++g)
    neighbours.insert(static_cast<int>(std::upper_bound(ranges, ranges + size + 1, colmap[g]) - ranges - 1));
  neighbours.erase(rank);
  const std::vector<int> mine(neighbours.begin(), neighbours.end());
  int count = static_cast<int>(mine.size());
  std::vector<int> counts(size), offsets(size + 1, 0);
  if (MPI_Allgather(&count, 1, MPI_INT, counts.data(), 1, MPI_INT, comm) != MPI_SUCCESS)
    throw std::runtime_error("RankColouredOrder: MPI_Allgather failed");
  std::partial_sum(counts.begin(), counts.end(), offsets.begin() + 1);
  std::vector<int> all(offsets[size]);
  if (MPI_Allgatherv(mine.data(), count, MPI_INT, all.data(), counts.data(), offsets.data(), MPI_INT, comm) !=
      MPI_SUCCESS)
    throw std::runtime_error("RankColouredOrder: MPI_Allgatherv failed");

  // Greedy colouring in rank order, the same on every rank. The gathered
  // lists are made symmetric first (a neighbour of q is q's neighbour).
  std::vector<std::vector<int>> adjacent(size);
  for (int q = 0; q < size; ++q)
    for (int k = offsets[q]; k < offsets[q + 1]; ++k) {
      adjacent[q].push_back(all[k]);
      adjacent[all[k]].push_back(q);
    }
  std::vector<int> colours(size, -1);
  for (int q = 0; q < size; ++q) {
    std::vector<char> used(adjacent[q].size() + 1, 0);  // some colour ≤ the degree is free
    for (int p : adjacent[q])
      if (colours[p] >= 0 && colours[p] < static_cast<int>(used.size())) used[colours[p]] = 1;
    colours[q] = static_cast<int>(std::find(used.begin(), used.end(), 0) - used.begin());
  }
  colour_ = colours[rank];
  n_colours_ = *std::max_element(colours.begin(), colours.end()) + 1;
}

}  // namespace cmg::parallel
