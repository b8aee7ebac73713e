// Monitors of the solver loop (loop_solver.hh): each adds its columns to the
// history rows of a LoopSolver. The energy J with the count of monotonicity
// violations (a monotone method — projected Gauss-Seidel, TNNMG, Kornhuber's
// truncated monotone multigrid — must never raise J beyond the round-off of
// evaluating it), the active set of a box-constrained problem and its
// changes, and the energy-norm error to a reference solution, whose rate is
// the honest one to report (DESIGN.md "Rates honestly"). solve_box_loop()
// uses all three; a user adds their own LoopMonitor beside them.
#pragma once

#include <vector>

#include "solver/box_problem.hh"
#include "solver/loop_solver.hh"

namespace cmg::solver {

/// Column `energy` = J(x_k) = ½ x_kᵀ A x_k − bᵀ x_k, and the number of
/// iterations whose J rose by more than
/// increase_tolerance · (|J_{k−1}| + |J_0 − J_{k−1}|) plus the round-off of
/// evaluating J, 64 ε (½ ‖x‖_∞ Σ_i |x_i| Σ_j |A_ij| + Σ_i |b_i x_i|).
/// A and b are lent. Uses the loop's A x where the norm keeps it.
class EnergyMonitor : public LoopMonitor {
 public:
  EnergyMonitor(const Matrix& A, const Vector& b, double increase_tolerance = 1e-12)
      : A_(A), b_(b), tolerance_(increase_tolerance) {}
  EnergyMonitor(Matrix&&, const Vector&, double = 1e-12) = delete;  // would dangle
  EnergyMonitor(const Matrix&, Vector&&, double = 1e-12) = delete;
  void start(const LoopState& state) override;
  void observe(const LoopState& state, IterationRecord& record) override;
  /// Monotonicity violations in the last solve.
  long increases() const { return increases_; }

 private:
  double energy(const LoopState& state);

  const Matrix& A_;
  const Vector& b_;
  double tolerance_;
  Vector row_abs_sum_, Ax_;
  double J_ = 0.0, J0_ = 0.0;
  long increases_ = 0;
};

/// Columns `active` = non-fixed dofs of x_k at a bound and `active_changes` =
/// dofs that entered or left that set in iteration k. The problem is lent.
class ActiveSetMonitor : public LoopMonitor {
 public:
  explicit ActiveSetMonitor(const BoxConstrainedProblem& problem) : problem_(problem) {}
  explicit ActiveSetMonitor(BoxConstrainedProblem&&) = delete;  // would dangle
  void start(const LoopState& state) override;
  void observe(const LoopState& state, IterationRecord& record) override;

 private:
  const BoxConstrainedProblem& problem_;
  DofMask active_, previous_;
};

/// Column `error` = ‖x_k − x*‖_A for a reference solution x* (A and x* lent).
/// Uses the loop's A x where the norm keeps it.
class ReferenceErrorMonitor : public LoopMonitor {
 public:
  ReferenceErrorMonitor(const Matrix& A, const Vector& reference) : A_(A), reference_(reference) {}
  ReferenceErrorMonitor(Matrix&&, const Vector&) = delete;  // would dangle
  ReferenceErrorMonitor(const Matrix&, Vector&&) = delete;
  void start(const LoopState& state) override;
  void observe(const LoopState& state, IterationRecord& record) override;

 private:
  const Matrix& A_;
  const Vector& reference_;
  Vector A_reference_, Ax_;
};

/// The asymptotic rate (asymptotic_rate) of the error column of `history`.
double error_rate(const std::vector<IterationRecord>& history);

}  // namespace cmg::solver
