// Block Gauss-Seidel sweeps: the smoother of the linear multigrid and the
// kernel structure that the projected smoother of monotone multigrid shares
// (Kornhuber 1994; Gräser & Kornhuber 2009).
//
// One pass per block row: r_i = b_i − Σ_j A_ij x_j (diagonal block included,
// with the current x), then x_i += D_i⁻¹ r_i. With D_i the exact diagonal
// block this is the classical block Gauss-Seidel; D_i comes from a separate
// BlockDiagonal so that it can be replaced (ℓ1 smoothers for MPI, truncation
// in TNNMG).
#pragma once

#include "solver/block_diagonal.hh"
#include "solver/types.hh"

namespace cmg::solver {

enum class SweepDirection {
  forward,   ///< blocks 0, 1, ..., n−1
  backward,  ///< blocks n−1, ..., 0
  symmetric  ///< one forward sweep followed by one backward sweep
};

const char* name(SweepDirection d);

/// One block Gauss-Seidel sweep on A x = b with block size BS ∈ {1, 2, 3}.
///
/// `inv_diag` must have been built for the same block size and the same
/// `fixed` mask: fixed dofs (mask true) are never changed, and their coupling
/// to the free dofs of their block acts like an off-diagonal term (the inverse
/// is restricted to the free dofs). `fixed` may be null (no fixed dofs).
/// A must be square, compressed, with rows a multiple of BS.
template <int BS>
void block_gauss_seidel_sweep(const Matrix& A, const Vector& b, Vector& x, const BlockDiagonal& inv_diag,
                              const DofMask* fixed, SweepDirection dir);

extern template void block_gauss_seidel_sweep<1>(const Matrix&, const Vector&, Vector&, const BlockDiagonal&,
                                                 const DofMask*, SweepDirection);
extern template void block_gauss_seidel_sweep<2>(const Matrix&, const Vector&, Vector&, const BlockDiagonal&,
                                                 const DofMask*, SweepDirection);
extern template void block_gauss_seidel_sweep<3>(const Matrix&, const Vector&, Vector&, const BlockDiagonal&,
                                                 const DofMask*, SweepDirection);

/// Runtime dispatch on block_size (1, 2 or 3; throws std::invalid_argument otherwise).
void block_gauss_seidel_sweep(int block_size, const Matrix& A, const Vector& b, Vector& x,
                              const BlockDiagonal& inv_diag, const DofMask* fixed, SweepDirection dir);

}  // namespace cmg::solver
