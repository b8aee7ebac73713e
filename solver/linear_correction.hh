// The linear correction of a TNNMG iteration as a replaceable part (DESIGN.md
// "One TNNMG iteration", step 3). Gräser & Kornhuber, J. Comput. Math. 27
// (2009), Sec. 4, and Gräser & Sander, IMA J. Numer. Anal. 39 (2019): the
// truncated linear problem Â c = r̂ may be solved inexactly by anything —
// the projection and the exact line search that follow make every
// correction a descent step, so TNNMG stays monotone and globally
// convergent whatever the correction is; its quality only sets the rate.
//
// Built in (chosen by TnnmgOptions::linear_correction): `cycles` truncated
// linear multigrid cycles one after the other, or as many CG iterations on
// the truncated matrix, each preconditioned by one cycle.
#pragma once

#include <string>

#include "solver/linear_multigrid.hh"
#include "solver/operator.hh"

namespace cmg::solver {

/// The truncated linear problem of one TNNMG iteration (all lent for the call).
struct TruncatedLinearSystem {
  const TruncatedOperator& matrix;  ///< Â: A with the rows and columns of `masked` cut
  const DofMask& masked;            ///< fixed and frozen dofs: r̂ and the correction are 0 there
  LinearMultigrid& multigrid;       ///< its cycle, already truncated to `masked`
};

/// c ≈ Â⁻¹ r̂. Stateful implementations are fine (one per TNNMG object).
class LinearCorrection {
 public:
  virtual ~LinearCorrection() = default;
  /// On entry c = 0 (size of r), r zero on the masked dofs; on return c must
  /// still be zero there (the frozen dofs stay on their bounds).
  virtual void compute(const TruncatedLinearSystem& system, const Vector& r, Vector& c) = 0;
  virtual std::string name() const = 0;
};

/// `cycles` truncated multigrid cycles from c = 0.
class MultigridCycleCorrection : public LinearCorrection {
 public:
  explicit MultigridCycleCorrection(int cycles = 1);
  void compute(const TruncatedLinearSystem& system, const Vector& r, Vector& c) override;
  std::string name() const override { return "cycles"; }

 private:
  int cycles_;
};

/// `iterations` CG steps on Â, each preconditioned by one cycle (a fixed
/// count, no tolerance: the line search does the rest). Needs a symmetric
/// cycle (symmetric smoother, pre = post smoothing).
class PcgCorrection : public LinearCorrection {
 public:
  explicit PcgCorrection(int iterations = 1);
  void compute(const TruncatedLinearSystem& system, const Vector& r, Vector& c) override;
  std::string name() const override { return "pcg"; }

 private:
  int iterations_;
};

}  // namespace cmg::solver
