#include "solver/gauss_seidel.hh"

#include <cassert>
#include <stdexcept>
#include <string>

#include "solver/sweep_kernel.hh"

namespace cmg::solver {

const char* name(SweepDirection d) {
  switch (d) {
    case SweepDirection::forward:
      return "forward";
    case SweepDirection::backward:
      return "backward";
    case SweepDirection::symmetric:
      return "symmetric";
  }
  return "?";
}

namespace {

template <int BS>
void sweep_pass(const kernel::Csr& A, const double* b, double* x, int n_blocks, const BlockDiagonal& D,
                const char* fixed, bool forward) {
  double r[BS], dx[BS];
  for (int s = 0; s < n_blocks; ++s) {
    const int i = forward ? s : n_blocks - 1 - s;
    const int row0 = BS * i;
    int n_fixed = 0;
    if (fixed)
      for (int a = 0; a < BS; ++a) n_fixed += fixed[row0 + a] != 0;
    if (n_fixed == BS) continue;
    if (n_fixed > 0) {
      // Residuals of fixed rows are not needed: their inverse rows are zero.
      for (int a = 0; a < BS; ++a) r[a] = fixed[row0 + a] ? 0.0 : kernel::row_residual(A, b, x, row0 + a);
    } else {
      kernel::block_residual<BS>(A, b, x, i, r, forward);
    }
    kernel::block_apply<BS>(D.inverse(i), r, dx);
    for (int a = 0; a < BS; ++a) x[row0 + a] += dx[a];
  }
}

}  // namespace

template <int BS>
void block_gauss_seidel_sweep(const Matrix& A, const Vector& b, Vector& x, const BlockDiagonal& inv_diag,
                              const DofMask* fixed, SweepDirection dir) {
  assert(A.rows() == A.cols() && A.rows() % BS == 0);
  assert(b.size() == A.rows() && x.size() == A.rows());
  assert(inv_diag.block_size() == BS && inv_diag.size() == A.rows());
  assert(!fixed || static_cast<long>(fixed->size()) == A.rows());
  assert(A.isCompressed());
  const kernel::Csr csr(A);
  const int nb = static_cast<int>(A.rows() / BS);
  const char* fx = fixed ? fixed->data() : nullptr;
  if (dir != SweepDirection::backward) sweep_pass<BS>(csr, b.data(), x.data(), nb, inv_diag, fx, true);
  if (dir != SweepDirection::forward) sweep_pass<BS>(csr, b.data(), x.data(), nb, inv_diag, fx, false);
}

template void block_gauss_seidel_sweep<1>(const Matrix&, const Vector&, Vector&, const BlockDiagonal&, const DofMask*,
                                          SweepDirection);
template void block_gauss_seidel_sweep<2>(const Matrix&, const Vector&, Vector&, const BlockDiagonal&, const DofMask*,
                                          SweepDirection);
template void block_gauss_seidel_sweep<3>(const Matrix&, const Vector&, Vector&, const BlockDiagonal&, const DofMask*,
                                          SweepDirection);

void block_gauss_seidel_sweep(int block_size, const Matrix& A, const Vector& b, Vector& x,
                              const BlockDiagonal& inv_diag, const DofMask* fixed, SweepDirection dir) {
  switch (block_size) {
    case 1:
      return block_gauss_seidel_sweep<1>(A, b, x, inv_diag, fixed, dir);
    case 2:
      return block_gauss_seidel_sweep<2>(A, b, x, inv_diag, fixed, dir);
    case 3:
      return block_gauss_seidel_sweep<3>(A, b, x, inv_diag, fixed, dir);
  }
  throw std::invalid_argument("block_gauss_seidel_sweep: block size must be 1, 2 or 3, got " +
                              std::to_string(block_size));
}

}  // namespace cmg::solver
