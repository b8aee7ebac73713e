// The linear smoother of the parallel multigrid cycle: symmetric block
// Gauß–Seidel over the d × d node blocks (the serial smoother of
// solver/gauss_seidel.hh), exact inside a rank and Jacobi across ranks, with
// the ℓ1 diagonal of processor_block_gauss_seidel.hh (Σ|a_ij| over the
// off-rank columns added to the diagonal of row i) so that every sweep is an
// energy descent — hence a convergent smoother — on any partition, which the
// plain hybrid sweep is not for strongly coupled rows.
//
// One application is a forward then a backward sweep (a symmetric operator,
// as CG around the cycle needs), each after one ghost update. Given to PCMG
// as a PCSHELL with a Richardson apply (as_pcmg_smoother), so that PETSc's
// cycle calls it without residual computations.
#pragma once

#include <vector>

#include "parallel/local_rows.hh"

namespace cmg::parallel {

class BlockGaussSeidelSmoother {
 public:
  /// A: MATMPIAIJ, symmetric, owned rows in node blocks of block_size with
  /// positive definite diagonal blocks (lent: its values are read here, not
  /// later). Collective.
  BlockGaussSeidelSmoother(Mat A, int block_size);

  /// A's values changed (same pattern): read them again. Not collective.
  void update_values(Mat A);

  /// `sweeps` symmetric sweeps on x for the right-hand side b; x = 0 first if
  /// zero_guess. Collective.
  void smooth(Vec b, Vec x, int sweeps, bool zero_guess);

  /// Installs this smoother (lent: it must outlive the KSP's use) as the
  /// Richardson smoother `ksp` of a PCMG level.
  void as_pcmg_smoother(KSP ksp);

 private:
  void invert_diagonal_blocks(PetscInt first);
  template <int BS>
  void sweep(const double* b, double* x, const double* ghost, bool forward) const;
  int bs_;
  LocalRows rows_;
  std::vector<double> inverse_;  // per block: (D_b + diag(ℓ))⁻¹, row-major bs × bs
};

}  // namespace cmg::parallel
