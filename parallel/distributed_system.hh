// A linear system of a parallel run as PETSc objects: the rows of the
// owned dofs (MATMPIAIJ, block size d, exact preallocation from the local
// rows) and the prolongations of the distributed hierarchy.
//
// The rows come from the serial assembly on the rank's local mesh
// (DistributedLevel::mesh, owned cells plus two ghost layers): the rows of
// owned nodes are complete there, Dirichlet elimination included, so they
// equal the serial rows entry by entry and nothing is communicated.
#pragma once

#include <memory>
#include <vector>

#include "contact/assembly.hh"
#include "parallel/distributed_hierarchy.hh"
#include "parallel/petsc_handle.hh"

namespace cmg::parallel {

struct DistributedLinearSystem {
  /// A's arrays: PETSc's split CSR (the owned columns numbered from the
  /// first owned dof, the others globally), which MatCreateMPIAIJWithSplitArrays
  /// uses in place. Declared before A, so that A goes first.
  struct SplitRows {
    std::vector<PetscInt> start, column, off_start, off_column;
    std::vector<PetscScalar> value, off_value;
  } storage;
  Handle<Mat> A;  ///< identity rows and columns at fixed dofs (as the serial system)
  Handle<Vec> b;  ///< b at fixed dofs = their Dirichlet values
  int block_size = 1;
  /// Per owned dof: Dirichlet (its row of the finest prolongation is dropped).
  std::vector<char> fixed;
  /// Rotated nodal frames (Signorini, contact/signorini.hh): per owned node
  /// its Q row-major (9 numbers, the columns its local axes), empty if no
  /// node is rotated. The solver's finest prolongation is then QᵀP.
  std::vector<double> frames;
  /// The owned rows' share of the Dirichlet energy offset (assemble_*'s
  /// energy_offset_rows): J = ½xᵀAx − bᵀx + Σ_ranks offset.
  double energy_offset = 0.0;
  /// Mortar pairs (parallel/distributed_mortar.hh): u = x̃ + change · x̃, the
  /// pairs' basis changes composed with every rotated frame minus the
  /// identity (`frames` is then empty), and x̃ = u + change_inverse · u;
  /// null without pairs.
  Handle<Mat> change, change_inverse;
  /// With mortar pairs: the solvers' prolongations P̂_1..P̂_level in solver
  /// coordinates ([l]: level l−1 → l; [0] empty) — the finest one
  /// change⁻¹ P, glued pairs' changes on every level. Shared by the copies
  /// of the system that the solvers truncate.
  std::shared_ptr<const std::vector<Handle<Mat>>> prolongations;
};

/// Rows in CSR with global column numbers (sorted within each row, as
/// PETSc's preallocation from CSR wants them), and the MATMPIAIJ made of them.
struct GlobalRows {
  std::vector<PetscInt> start{0}, column;
  std::vector<PetscScalar> value;
  /// Appends a row (entries sorted here, duplicates summed); clears `entries`.
  void add_row(std::vector<std::pair<PetscInt, PetscScalar>>& entries);
};
Handle<Mat> make_matrix(MPI_Comm comm, PetscInt local_rows, PetscInt local_cols, PetscInt rows, PetscInt cols,
                        int block_size, const GlobalRows& csr);

/// The owned rows of `local` (assembled on h.level(level).mesh; assembled with
/// energy_offset_rows = the owned dofs, its energy_offset is this rank's share).
/// Collective. Throws std::invalid_argument if local does not fit the level.
DistributedLinearSystem distribute(const DistributedGridHierarchy& h, int level, const contact::LinearSystem& local);

/// P_l (l ≥ 1: level l−1 → l) on dofs, node-major blocks of block_size;
/// rows of the dofs marked in `drop_rows` (owned dofs of level l, may be
/// null) left empty; with `frames` (DistributedLinearSystem::frames, may be
/// null or empty) the rows of each owned node multiplied by its Qᵀ.
/// Collective.
Handle<Mat> distributed_prolongation(const DistributedGridHierarchy& h, int l, int block_size,
                                     const std::vector<char>* drop_rows = nullptr,
                                     const std::vector<double>* frames = nullptr);

/// The prolongation into level l the solvers of `system` (on level `level`)
/// use: system.prolongations[l] if set, else the grid's P_l with the frames
/// on the finest (distributed_prolongation); rows marked in `drop_rows`
/// (owned dofs of level l, may be null) zero. Collective.
Handle<Mat> solver_prolongation(const DistributedGridHierarchy& h, const DistributedLinearSystem& system, int level,
                                int l, const std::vector<char>* drop_rows = nullptr);

/// The values of x (owned dofs) at every node of the level's local mesh,
/// owned nodes and copies (node-major, d per node). Collective.
solver::Vector local_values(const DistributedLevel& level, int d, Vec x);

/// The owned entries of v, as a std::vector (for gather_nodal).
std::vector<double> owned_values(Vec v);

}  // namespace cmg::parallel
