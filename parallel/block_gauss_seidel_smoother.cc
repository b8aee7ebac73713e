#include "parallel/block_gauss_seidel_smoother.hh"

#include <petscksp.h>

#include <Eigen/Dense>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/sweep_kernel.hh"

namespace cmg::parallel {

BlockGaussSeidelSmoother::BlockGaussSeidelSmoother(Mat A, int block_size) : bs_(block_size), rows_(A) {
  const int n = rows_.n_rows();
  if (bs_ < 1 || bs_ > 3 || n % bs_ != 0)
    throw std::invalid_argument("BlockGaussSeidelSmoother: block size " + std::to_string(bs_) + " for " +
                                std::to_string(n) + " owned rows");
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(A, &first, &end));
  invert_diagonal_blocks(first);
}

void BlockGaussSeidelSmoother::update_values(Mat A) {
  rows_.refresh();
  PetscInt first = 0, end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(A, &first, &end));
  invert_diagonal_blocks(first);
}

void BlockGaussSeidelSmoother::invert_diagonal_blocks(PetscInt first) {
  const int n = rows_.n_rows();
  inverse_.resize(static_cast<std::size_t>(n) * bs_);
  Eigen::MatrixXd D(bs_, bs_);
  for (int blk = 0; blk < n / bs_; ++blk) {
    D.setZero();
    for (int a = 0; a < bs_; ++a) {
      const int i = blk * bs_ + a;
      for (PetscInt k = rows_.start[i]; k < rows_.start[i + 1]; ++k) {
        const PetscInt j = rows_.column[k] - blk * bs_;
        if (j >= 0 && j < bs_) D(a, j) += rows_.value[k];
      }
      for (PetscInt k = rows_.off_start[i]; k < rows_.off_start[i + 1]; ++k) D(a, a) += std::abs(rows_.off_value[k]);
    }
    const Eigen::LLT<Eigen::MatrixXd> llt(D);
    if (llt.info() != Eigen::Success)
      throw std::runtime_error("BlockGaussSeidelSmoother: the diagonal block of dofs " +
                               std::to_string(first + blk * bs_) + ".." + std::to_string(first + blk * bs_ + bs_ - 1) +
                               " is not positive definite");
    const Eigen::MatrixXd inv = llt.solve(Eigen::MatrixXd::Identity(bs_, bs_));
    for (int a = 0; a < bs_; ++a)
      for (int c = 0; c < bs_; ++c) inverse_[(static_cast<std::size_t>(blk) * bs_ + a) * bs_ + c] = inv(a, c);
  }
}

template <int BS>
void BlockGaussSeidelSmoother::sweep(const double* b, double* x, const double* ghost, bool forward) const {
  static_assert(sizeof(PetscInt) == sizeof(int), "the serial kernels take int indices");
  const int blocks = rows_.n_rows() / BS;
  // The rank's own columns by the serial kernel (solver/sweep_kernel.hh:
  // partial sums, shared column lists), the off-rank ones after.
  const solver::kernel::Csr own(rows_.start, rows_.column, rows_.value);
  const PetscInt *off_start = rows_.off_start, *off_col = rows_.off_column;
  const double* off_val = rows_.off_value;
  const bool has_ghosts = rows_.n_ghosts() > 0;
  double rho[BS], delta[BS];
  for (int step = 0; step < blocks; ++step) {
    const int blk = forward ? step : blocks - 1 - step;
    solver::kernel::block_residual<BS>(own, b, x, blk, rho, forward);
    if (has_ghosts)
      for (int a = 0; a < BS; ++a) {
        const int i = blk * BS + a;
        for (PetscInt k = off_start[i]; k < off_start[i + 1]; ++k) rho[a] -= off_val[k] * ghost[off_col[k]];
      }
    solver::kernel::block_apply<BS>(inverse_.data() + static_cast<std::size_t>(blk) * BS * BS, rho, delta);
    for (int a = 0; a < BS; ++a) x[blk * BS + a] += delta[a];
  }
}

void BlockGaussSeidelSmoother::smooth(Vec b, Vec x, int sweeps, bool zero_guess) {
  if (zero_guess) CMG_PETSC_CALL(VecSet(x, 0.0));
  for (int s = 0; s < 2 * sweeps; ++s) {
    const double* ghost = rows_.ghosts(x);
    const PetscScalar* ba = nullptr;
    PetscScalar* xa = nullptr;
    CMG_PETSC_CALL(VecGetArrayRead(b, &ba));
    CMG_PETSC_CALL(VecGetArray(x, &xa));
    const bool forward = s % 2 == 0;
    if (bs_ == 1) sweep<1>(ba, xa, ghost, forward);
    if (bs_ == 2) sweep<2>(ba, xa, ghost, forward);
    if (bs_ == 3) sweep<3>(ba, xa, ghost, forward);
    CMG_PETSC_CALL(VecRestoreArray(x, &xa));
    CMG_PETSC_CALL(VecRestoreArrayRead(b, &ba));
  }
}

namespace {

PetscErrorCode apply_richardson(PC pc, Vec b, Vec x, Vec, PetscReal, PetscReal, PetscReal, PetscInt its,
                                PetscBool zero_guess, PetscInt* done, PCRichardsonConvergedReason* reason) {
  void* ctx = nullptr;
  PetscCall(PCShellGetContext(pc, &ctx));
  try {
    static_cast<BlockGaussSeidelSmoother*>(ctx)->smooth(b, x, static_cast<int>(its), zero_guess == PETSC_TRUE);
  } catch (const std::exception&) {
    return PETSC_ERR_LIB;
  }
  *done = its;
  *reason = PCRICHARDSON_CONVERGED_ITS;
  return 0;
}

PetscErrorCode apply_once(PC pc, Vec b, Vec x) {  // y = M⁻¹ b: one symmetric sweep from zero
  void* ctx = nullptr;
  PetscCall(PCShellGetContext(pc, &ctx));
  try {
    static_cast<BlockGaussSeidelSmoother*>(ctx)->smooth(b, x, 1, true);
  } catch (const std::exception&) {
    return PETSC_ERR_LIB;
  }
  return 0;
}

}  // namespace

void BlockGaussSeidelSmoother::as_pcmg_smoother(KSP ksp) {
  PC pc;
  CMG_PETSC_CALL(KSPSetType(ksp, KSPRICHARDSON));
  CMG_PETSC_CALL(KSPGetPC(ksp, &pc));
  CMG_PETSC_CALL(PCSetType(pc, PCSHELL));
  CMG_PETSC_CALL(PCShellSetContext(pc, this));
  CMG_PETSC_CALL(PCShellSetApply(pc, &apply_once));
  CMG_PETSC_CALL(PCShellSetApplyRichardson(pc, &apply_richardson));
  CMG_PETSC_CALL(PCShellSetName(pc, "ContactMG block Gauss-Seidel (l1 across ranks)"));
}

}  // namespace cmg::parallel
