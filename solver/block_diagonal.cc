#include "solver/block_diagonal.hh"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/detail/small_dense.hh"

namespace cmg::solver {

BlockDiagonal::BlockDiagonal(const Matrix& A, int block_size, const DofMask* fixed) : bs_(block_size) {
  if (block_size < 1 || block_size > 3)
    throw std::invalid_argument("BlockDiagonal: block size must be 1, 2 or 3, got " + std::to_string(block_size));
  if (A.rows() != A.cols() || A.rows() % block_size != 0)
    throw std::invalid_argument("BlockDiagonal: matrix " + std::to_string(A.rows()) + "x" + std::to_string(A.cols()) +
                                " is not square with blocks of " + std::to_string(block_size));
  if (fixed && static_cast<long>(fixed->size()) != A.rows())
    throw std::invalid_argument("BlockDiagonal: mask size does not match the matrix");
  n_blocks_ = static_cast<int>(A.rows() / block_size);
  blocks_.assign(static_cast<size_t>(n_blocks_) * bs_ * bs_, 0.0);
  inverses_.assign(blocks_.size(), 0.0);
  if (bs_ == 1) {  // scalar problems: the diagonal entry itself, found by bisection in the sorted row
    const int *outer = A.outerIndexPtr(), *inner = A.innerIndexPtr();
    const double* val = A.valuePtr();
    for (int i = 0; i < n_blocks_; ++i) {
      const int* end = inner + outer[i + 1];
      const int* it = std::lower_bound(inner + outer[i], end, i);
      blocks_[i] = (it != end && *it == i) ? val[it - inner] : 0.0;
      invert_block(i, fixed);
    }
    return;
  }
  for (int i = 0; i < n_blocks_; ++i) {
    read_block(A, i);
    invert_block(i, fixed);
  }
}

BlockDiagonal BlockDiagonal::from_blocks(std::vector<double> blocks, int block_size, const DofMask* fixed) {
  BlockDiagonal D;
  if (block_size < 1 || block_size > 3 || blocks.size() % (block_size * block_size) != 0)
    throw std::invalid_argument("BlockDiagonal::from_blocks: bad block size or length");
  D.bs_ = block_size;
  D.n_blocks_ = static_cast<int>(blocks.size() / (block_size * block_size));
  if (fixed && static_cast<long>(fixed->size()) != D.size())
    throw std::invalid_argument("BlockDiagonal::from_blocks: mask size does not match");
  D.blocks_ = std::move(blocks);
  D.inverses_.assign(D.blocks_.size(), 0.0);
  for (int i = 0; i < D.n_blocks_; ++i) D.invert_block(i, fixed);
  return D;
}

void BlockDiagonal::update_blocks(const Matrix& A, std::span<const int> blocks, const DofMask* fixed) {
  for (int i : blocks) {
    read_block(A, i);
    invert_block(i, fixed);
  }
}

void BlockDiagonal::set_block(int i, const double* block, const DofMask* fixed) {
  std::copy(block, block + bs_ * bs_, &blocks_[static_cast<size_t>(i) * bs_ * bs_]);
  invert_block(i, fixed);
}

void BlockDiagonal::read_block(const Matrix& A, int i) {
  double* B = &blocks_[static_cast<size_t>(i) * bs_ * bs_];
  std::fill(B, B + bs_ * bs_, 0.0);
  const int row0 = bs_ * i;
  for (int a = 0; a < bs_; ++a) {
    const int row = row0 + a;
    for (int k = A.outerIndexPtr()[row]; k < A.outerIndexPtr()[row + 1]; ++k) {
      const int c = A.innerIndexPtr()[k] - row0;
      if (c >= 0 && c < bs_) B[a * bs_ + c] += A.valuePtr()[k];
    }
  }
}

void BlockDiagonal::invert_block(int i, const DofMask* fixed) {
  const double* B = block(i);
  if (bs_ == 1) {  // as small_dense::invert_spd(1, ...) computes it, to the last bit
    const double s = B[0];
    const bool free = !fixed || !(*fixed)[i];
    if (free && (!(s > 0.0) || !std::isfinite(s)))
      throw std::runtime_error("BlockDiagonal: diagonal entry " + std::to_string(i) + " is not positive");
    const double L = free ? std::sqrt(s) : 0.0;
    inverses_[i] = free ? (1.0 / L) / L : 0.0;
    return;
  }
  double* Inv = &inverses_[static_cast<size_t>(i) * bs_ * bs_];
  std::fill(Inv, Inv + bs_ * bs_, 0.0);
  int idx[3], m = 0;
  for (int a = 0; a < bs_; ++a)
    if (!fixed || !(*fixed)[bs_ * i + a]) idx[m++] = a;
  if (m == 0) return;
  double M[9], inv[9];
  for (int p = 0; p < m; ++p)
    for (int q = 0; q < m; ++q) M[p * m + q] = B[idx[p] * bs_ + idx[q]];
  if (!small_dense::invert_spd(m, M, inv))
    throw std::runtime_error("BlockDiagonal: diagonal block " + std::to_string(i) + " (dofs " +
                             std::to_string(bs_ * i) + ".." + std::to_string(bs_ * i + bs_ - 1) +
                             ") is not positive definite on its free dofs");
  for (int p = 0; p < m; ++p)
    for (int q = 0; q < m; ++q) Inv[idx[p] * bs_ + idx[q]] = inv[p * m + q];
}

}  // namespace cmg::solver
