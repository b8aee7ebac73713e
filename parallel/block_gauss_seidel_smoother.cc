#include "parallel/block_gauss_seidel_smoother.hh"

#include <petscksp.h>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "solver/sweep_kernel.hh"

namespace cmg::parallel {

BlockGaussSeidelSmoother::BlockGaussSeidelSmoother(Mat A, int block_size, RankCoupling coupling)
    : bs_(block_size), coupling_(coupling), rows_(A), order_(A, block_size) {
  const int n = rows_.n_rows();
  if (bs_ < 1 || bs_ > 3 || n % bs_ != 0)
    throw std::invalid_argument("BlockGaussSeidelSmoother: block size " + std::to_string(bs_) + " for " +
                                std::to_string(n) + " owned rows");
  PetscInt end = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(A, &first_, &end));
  read_diagonal_blocks();
}

void BlockGaussSeidelSmoother::update_values(Mat) {
  rows_.refresh();
  read_diagonal_blocks();
}

void BlockGaussSeidelSmoother::read_diagonal_blocks() {
  const int n = rows_.n_rows();
  std::vector<double> blocks(static_cast<std::size_t>(n) * bs_, 0.0);
  for (int blk = 0; blk < n / bs_; ++blk) {
    double* D = &blocks[static_cast<std::size_t>(blk) * bs_ * bs_];
    for (int a = 0; a < bs_; ++a) {
      const int i = blk * bs_ + a;
      for (PetscInt k = rows_.start[i]; k < rows_.start[i + 1]; ++k) {
        const PetscInt j = rows_.column[k] - blk * bs_;
        if (j >= 0 && j < bs_) D[a * bs_ + j] += rows_.value[k];
      }
      if (coupling_ == RankCoupling::l1)
        for (PetscInt k = rows_.off_start[i]; k < rows_.off_start[i + 1]; ++k)
          D[a * bs_ + a] += std::abs(rows_.off_value[k]);
    }
  }
  try {
    diagonal_ = solver::BlockDiagonal::from_blocks(std::move(blocks), bs_, mask_.empty() ? nullptr : &mask_);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error("BlockGaussSeidelSmoother (this rank's dofs from " + std::to_string(first_) +
                             ", numbered from 0 here): " + e.what());
  }
}

void BlockGaussSeidelSmoother::set_mask(const std::vector<char>& mask) {
  if (!mask.empty() && static_cast<int>(mask.size()) != rows_.n_rows())
    throw std::invalid_argument("BlockGaussSeidelSmoother::set_mask: not one flag per owned dof");
  const std::vector<char> old = mask_.empty() ? std::vector<char>(rows_.n_rows(), 0) : mask_;
  mask_ = mask.empty() ? std::vector<char>(rows_.n_rows(), 0) : mask;
  for (int blk = 0; blk < rows_.n_rows() / bs_; ++blk) {
    bool changed = false;
    for (int a = 0; a < bs_; ++a) changed = changed || old[blk * bs_ + a] != mask_[blk * bs_ + a];
    if (!changed) continue;
    double block[9];
    std::copy(diagonal_.block(blk), diagonal_.block(blk) + bs_ * bs_, block);
    try {
      diagonal_.set_block(blk, block, &mask_);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error("BlockGaussSeidelSmoother (this rank's dofs from " + std::to_string(first_) +
                               ", numbered from 0 here): " + e.what());
    }
  }
}

template <int BS>
void BlockGaussSeidelSmoother::sweep_blocks(Vec bv, Vec xv, const std::vector<int>* blocks, const double* ghost,
                                            bool forward) const {
  static_assert(sizeof(PetscInt) == sizeof(int), "the serial kernels take int indices");
  const PetscScalar* b = nullptr;
  PetscScalar* x = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(bv, &b));
  CMG_PETSC_CALL(VecGetArray(xv, &x));
  const int n = blocks ? static_cast<int>(blocks->size()) : rows_.n_rows() / BS;
  // The rank's own columns by the serial kernel (solver/sweep_kernel.hh:
  // partial sums, shared column lists), the off-rank ones after.
  const solver::kernel::Csr own(rows_.start, rows_.column, rows_.value);
  const PetscInt *off_start = rows_.off_start, *off_col = rows_.off_column;
  const double* off_val = rows_.off_value;
  double rho[BS], delta[BS];
  for (int step = 0; step < n; ++step) {
    const int k = forward ? step : n - 1 - step;
    const int blk = blocks ? (*blocks)[k] : k;
    solver::kernel::block_residual<BS>(own, b, x, blk, rho, forward);
    if (ghost)
      for (int a = 0; a < BS; ++a) {
        const int i = blk * BS + a;
        for (PetscInt e = off_start[i]; e < off_start[i + 1]; ++e) rho[a] -= off_val[e] * ghost[off_col[e]];
      }
    solver::kernel::block_apply<BS>(diagonal_.inverse(blk), rho, delta);
    for (int a = 0; a < BS; ++a) x[blk * BS + a] += delta[a];
  }
  CMG_PETSC_CALL(VecRestoreArray(xv, &x));
  CMG_PETSC_CALL(VecRestoreArrayRead(bv, &b));
}

template <int BS>
void BlockGaussSeidelSmoother::sweep(Vec b, Vec x, bool forward) {
  if (coupling_ != RankCoupling::coloured) {
    sweep_blocks<BS>(b, x, nullptr, rows_.n_ghosts() > 0 ? rows_.ghosts(x) : nullptr, forward);
    return;
  }
  order_.sweep(rows_, x, forward, [&](const std::vector<int>& blocks, const double* ghost) {
    sweep_blocks<BS>(b, x, &blocks, ghost, forward);
  });
}

void BlockGaussSeidelSmoother::smooth(Vec b, Vec x, int sweeps, bool zero_guess, SweepOrder order) {
  if (zero_guess) CMG_PETSC_CALL(VecSet(x, 0.0));
  const bool forward = order == SweepOrder::forward;
  for (int s = 0; s < sweeps; ++s) {
    if (bs_ == 1) sweep<1>(b, x, forward);
    if (bs_ == 2) sweep<2>(b, x, forward);
    if (bs_ == 3) sweep<3>(b, x, forward);
  }
}

namespace {

PetscErrorCode apply_richardson(PC pc, Vec b, Vec x, Vec, PetscReal, PetscReal, PetscReal, PetscInt its,
                                PetscBool zero_guess, PetscInt* done, PCRichardsonConvergedReason* reason) {
  void* ctx = nullptr;
  PetscCall(PCShellGetContext(pc, &ctx));
  try {
    const auto* shell = static_cast<BlockGaussSeidelSmoother::Shell*>(ctx);
    shell->smoother->smooth(b, x, static_cast<int>(its), zero_guess == PETSC_TRUE, shell->order);
  } catch (const std::exception&) {
    return PETSC_ERR_LIB;
  }
  *done = its;
  *reason = PCRICHARDSON_CONVERGED_ITS;
  return 0;
}

PetscErrorCode apply_once(PC pc, Vec b, Vec x) {  // y = M⁻¹ b: one sweep from zero
  void* ctx = nullptr;
  PetscCall(PCShellGetContext(pc, &ctx));
  try {
    const auto* shell = static_cast<BlockGaussSeidelSmoother::Shell*>(ctx);
    shell->smoother->smooth(b, x, 1, true, shell->order);
  } catch (const std::exception&) {
    return PETSC_ERR_LIB;
  }
  return 0;
}

}  // namespace

void BlockGaussSeidelSmoother::as_pcmg_smoother(KSP ksp, SweepOrder order) {
  PC pc;
  CMG_PETSC_CALL(KSPSetType(ksp, KSPRICHARDSON));
  CMG_PETSC_CALL(KSPGetPC(ksp, &pc));
  CMG_PETSC_CALL(PCSetType(pc, PCSHELL));
  CMG_PETSC_CALL(PCShellSetContext(pc, &shells_[order == SweepOrder::forward ? 0 : 1]));
  CMG_PETSC_CALL(PCShellSetApply(pc, &apply_once));
  CMG_PETSC_CALL(PCShellSetApplyRichardson(pc, &apply_richardson));
  CMG_PETSC_CALL(PCShellSetName(pc, coupling_ == RankCoupling::coloured
                                        ? "ContactMG block Gauss-Seidel (rank-coloured order)"
                                        : "ContactMG block Gauss-Seidel (Jacobi across ranks)"));
}

}  // namespace cmg::parallel
