#include "solver/loop_monitors.hh"

#include <cmath>
#include <limits>

#include "solver/operator.hh"

namespace cmg::solver {

// J from the loop's A x if it keeps one, else from a product of our own.
double EnergyMonitor::energy(const LoopState& state) {
  const Vector* Ax = state.product;
  if (!Ax) {
    multiply(A_, state.x, Ax_);
    Ax = &Ax_;
  }
  return 0.5 * state.x.dot(*Ax) - b_.dot(state.x);
}

void EnergyMonitor::start(const LoopState& state) {
  row_abs_sum_.resize(0);  // of A_, built when first needed
  J_ = J0_ = energy(state);
  increases_ = 0;
}

void EnergyMonitor::observe(const LoopState& state, IterationRecord& record) {
  const Vector& x = state.x;
  const double J_new = energy(state);
  const double allowed = J_ + tolerance_ * (std::abs(J_) + std::abs(J0_ - J_));
  // Round-off of evaluating J itself: the sums behind Ax, xᵀAx and bᵀx
  // cancel, so their error scales with |x|ᵀ|A||x| + Σ|b_i x_i| (bounded by
  // ‖x‖_∞ Σ_i |x_i| Σ_j |A_ij|), not with |J|. Only an energy above the
  // tolerance needs it (it costs a pass over A the first time and five over
  // the vectors each time: a tenth of a multigrid iteration on the membrane).
  if (J_new > allowed) {
    if (row_abs_sum_.size() != A_.rows()) {
      row_abs_sum_ = Vector::Zero(A_.rows());
      for (int i = 0; i < A_.outerSize(); ++i)
        for (Matrix::InnerIterator it(A_, i); it; ++it) row_abs_sum_[i] += std::abs(it.value());
    }
    const double J_roundoff =
        64.0 * std::numeric_limits<double>::epsilon() *
        (0.5 * x.lpNorm<Eigen::Infinity>() * x.cwiseAbs().dot(row_abs_sum_) + b_.cwiseProduct(x).cwiseAbs().sum());
    if (J_new > allowed + J_roundoff) ++increases_;
  }
  J_ = J_new;
  record.energy = J_new;
}

void ActiveSetMonitor::start(const LoopState& state) { problem_.active_set(state.x, previous_); }

void ActiveSetMonitor::observe(const LoopState& state, IterationRecord& record) {
  problem_.active_set(state.x, active_);
  long n_active = 0, changes = 0;
  for (size_t i = 0; i < active_.size(); ++i) {
    n_active += active_[i];
    changes += active_[i] != previous_[i];
  }
  record.active = n_active;
  record.active_changes = changes;
  previous_.swap(active_);
}

void ReferenceErrorMonitor::start(const LoopState&) { multiply(A_, reference_, A_reference_); }

void ReferenceErrorMonitor::observe(const LoopState& state, IterationRecord& record) {
  const Vector* Ax = state.product;
  if (!Ax) {
    multiply(A_, state.x, Ax_);
    Ax = &Ax_;
  }
  const double e2 = (state.x - reference_).dot(*Ax - A_reference_);
  record.error = std::sqrt(std::max(e2, 0.0));
}

double error_rate(const std::vector<IterationRecord>& history) {
  std::vector<IterationRecord> e(history);
  for (auto& r : e) r.norm = r.error;
  return asymptotic_rate(e);
}

}  // namespace cmg::solver
