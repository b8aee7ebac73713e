// The diagonal blocks of a block-structured matrix and their inverses, as used
// by the (projected) block Gauss-Seidel smoothers.
//
// Kept as a separate, replaceable object rather than read from A inside the
// sweep: a processor-block Gauss-Seidel under MPI needs the ℓ1-modified
// diagonal (D_i + Σ_{off-rank j} |a_ij|, see DESIGN.md "Room for what comes
// next") to stay an energy descent, and TNNMG changes the set of frozen dofs
// from one iteration to the next (update_blocks).
#pragma once

#include <span>
#include <vector>

#include "solver/types.hh"

namespace cmg::solver {

/// Dense d×d diagonal blocks D_i (row-major) of a matrix with block size d,
/// with inverses restricted to the non-fixed dofs: rows and columns of fixed
/// components are zero in the stored inverse, so that x_i += D_i⁻¹ r_i never
/// changes a fixed dof and treats its coupling to the free dofs of the same
/// block like an off-diagonal term.
///
/// Throws std::runtime_error when the free part of a block is not positive
/// definite (names the block and its first dof).
class BlockDiagonal {
 public:
  BlockDiagonal() = default;
  /// Reads the diagonal blocks of A (A.rows() must be a multiple of block_size).
  /// `fixed` (lent for the call) marks dofs excluded from the inverse.
  BlockDiagonal(const Matrix& A, int block_size, const DofMask* fixed = nullptr);
  /// From given blocks (n_blocks·d·d values, row-major per block), e.g. an
  /// ℓ1-modified diagonal.
  static BlockDiagonal from_blocks(std::vector<double> blocks, int block_size, const DofMask* fixed = nullptr);

  /// Re-reads the given blocks from A and re-inverts them with the new mask.
  void update_blocks(const Matrix& A, std::span<const int> blocks, const DofMask* fixed);
  /// Replaces block i by `block` (d·d values, row-major).
  void set_block(int i, const double* block, const DofMask* fixed);

  int block_size() const { return bs_; }
  int n_blocks() const { return n_blocks_; }
  int size() const { return n_blocks_ * bs_; }
  const double* block(int i) const { return &blocks_[static_cast<size_t>(i) * bs_ * bs_]; }
  const double* inverse(int i) const { return &inverses_[static_cast<size_t>(i) * bs_ * bs_]; }

 private:
  void read_block(const Matrix& A, int i);
  void invert_block(int i, const DofMask* fixed);

  int bs_ = 1, n_blocks_ = 0;
  std::vector<double> blocks_, inverses_;
};

}  // namespace cmg::solver
