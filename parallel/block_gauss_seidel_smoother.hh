// The linear smoother of the parallel multigrid cycle: block Gauß–Seidel
// over the d × d node blocks (the serial smoother of solver/gauss_seidel.hh)
// on a rank's rows, the couplings across ranks treated by RankCoupling: by
// default in the rank-coloured order of rank_colouring.hh, so that a sweep is
// exact Gauß–Seidel in one global order on any partition — as strong as the
// serial sweep, and a convergent smoother; or Jacobi across ranks with the
// ℓ1 diagonal (Σ|a_ij| over the off-rank columns added to the diagonal of
// row i), an energy descent with one ghost update per sweep but weaker at
// the interfaces (processor_block_gauss_seidel.hh proves both).
//
// A sweep runs forward or backward over the blocks. As in the serial cycle
// (solver/linear_multigrid.hh, smoother = "symmetric"), PCMG gets a forward
// smoother before the coarse correction and a backward one after it, so that
// the V-cycle is a symmetric operator, as CG around it needs (the coloured
// backward sweep is the forward one's exact reverse). Given to PCMG as a
// PCSHELL with a Richardson apply (as_pcmg_smoother), so that PETSc's cycle
// calls it without residual computations.
#pragma once

#include <vector>

#include "parallel/local_rows.hh"
#include "parallel/processor_block_gauss_seidel.hh"
#include "parallel/rank_colouring.hh"
#include "solver/block_diagonal.hh"

namespace cmg::parallel {

class BlockGaussSeidelSmoother {
 public:
  /// A: MATMPIAIJ, symmetric, owned rows in node blocks of block_size with
  /// positive definite diagonal blocks (lent: its values are read here, not
  /// later). Collective.
  BlockGaussSeidelSmoother(Mat A, int block_size, RankCoupling coupling = RankCoupling::coloured);

  /// A's values changed (same pattern): read them again. Not collective.
  void update_values(Mat A);
  /// Dofs (one flag per owned dof) the sweeps leave unchanged: their rows
  /// and columns are cut from the diagonal blocks' inverses, as if A's rows
  /// and columns there were those of the identity (TNNMG's truncated matrix
  /// without building it). Empty: none. Only the blocks whose flags changed
  /// are inverted again. Not collective.
  void set_mask(const std::vector<char>& mask);

  /// `sweeps` sweeps in the given order on x for the right-hand side b; x = 0
  /// first if zero_guess. Collective.
  void smooth(Vec b, Vec x, int sweeps, bool zero_guess, SweepOrder order);

  /// Installs this smoother (lent: it must outlive the KSP's use) as the
  /// Richardson smoother `ksp` of a PCMG level, sweeping in `order`.
  void as_pcmg_smoother(KSP ksp, SweepOrder order);

  /// What a PCSHELL of as_pcmg_smoother holds.
  struct Shell {
    BlockGaussSeidelSmoother* smoother;
    SweepOrder order;
  };

 private:
  void read_diagonal_blocks();
  template <int BS>
  void sweep(Vec b, Vec x, bool forward);
  /// The given blocks (nullptr: all) in order, ghost values from `ghost`
  /// (nullptr: the blocks have no off-rank columns, or there are none).
  template <int BS>
  void sweep_blocks(Vec b, Vec x, const std::vector<int>* blocks, const double* ghost, bool forward) const;
  int bs_;
  RankCoupling coupling_;
  LocalRows rows_;
  RankColouredOrder order_;
  PetscInt first_ = 0;              // the first owned row (for messages)
  solver::BlockDiagonal diagonal_;  // D_b (+ diag(ℓ) for l1) per block, inverted on the unmasked dofs
  std::vector<char> mask_;
  Shell shells_[2] = {{this, SweepOrder::forward}, {this, SweepOrder::backward}};
};

}  // namespace cmg::parallel
