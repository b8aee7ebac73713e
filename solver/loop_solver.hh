// The iteration-step / solver-loop / norm split of dune-solvers (Gräser,
// Sander): an IterationStep performs one sweep or cycle, solve_loop() owns the
// stopping criterion and the history table, EnergyNorm measures corrections.
#pragma once

#include <functional>
#include <string>

#include "solver/solve_result.hh"
#include "solver/types.hh"

namespace cmg::solver {

class LinearMultigrid;

/// One iteration of some method: x ← Φ(x). Owns whatever state the method
/// needs between iterations.
class IterationStep {
 public:
  virtual ~IterationStep() = default;
  virtual void iterate(Vector& x) = 0;
  virtual std::string name() const { return "iteration step"; }
};

/// ‖v‖_A = sqrt(vᵀ A v) for a symmetric positive (semi)definite A (lent).
class EnergyNorm {
 public:
  explicit EnergyNorm(const Matrix& A) : A_(A) {}
  explicit EnergyNorm(Matrix&&) = delete;  // would dangle
  double operator()(const Vector& v) const;
  /// vᵀ A w (no temporaries).
  double inner(const Vector& v, const Vector& w) const;
  const Matrix& matrix() const { return A_; }

 private:
  const Matrix& A_;
};

struct LoopOptions {
  int max_iterations = 100;
  double tolerance = 1e-8;  ///< on ‖x_k − x_{k−1}‖, relative to the first correction norm
  /// Stop on ‖x_k − x_{k−1}‖_A ≤ tolerance · ‖x_k‖_A (the relative correction
  /// of the iterate) instead of relative to the first correction. Needed for
  /// nested iteration, whose first correction is already small; the same
  /// criterion for every solver compared.
  bool relative_to_iterate = false;
  bool verbose = false;     ///< print a table to stdout when no on_iteration is set
  std::function<void(const IterationRecord&)> on_iteration;  ///< table line printer, set by apps
};

/// Iterates `step` until the energy norm of the correction drops below
/// tolerance · (first correction norm), or max_iterations. History rows:
/// iteration k, norm = ‖x_k − x_{k−1}‖, rate = norm / previous norm.
/// A NaN or infinite correction stops the loop (not converged, reason says so).
SolveResult solve_loop(IterationStep& step, Vector& x, const EnergyNorm& norm,
                       const LoopOptions& options);

/// One multigrid cycle for A x = b as an IterationStep (multigrid and b lent).
class LinearMultigridStep : public IterationStep {
 public:
  LinearMultigridStep(LinearMultigrid& mg, const Vector& b) : mg_(mg), b_(b) {}
  LinearMultigridStep(LinearMultigrid&, Vector&&) = delete;  // would dangle
  void iterate(Vector& x) override;
  std::string name() const override { return "linear multigrid cycle"; }

 private:
  LinearMultigrid& mg_;
  const Vector& b_;
};

namespace detail {
/// Shared by the loops: prints one table line (iteration, norm, rate, ...).
void print_record(const IterationRecord& r, bool header);
/// Finishes a result: rate, final norm, converged flag from the history.
std::string describe_stop(int iterations, int max_iterations);
/// The correction test shared by the solver loops: true (and `reason` set)
/// when the k-th correction norm meets options.tolerance, relative to the
/// first correction or (relative_to_iterate) to `iterate_norm` = ‖x_k‖_A.
bool correction_converged(const LoopOptions& options, int k, double norm, double first_norm,
                          double iterate_norm, std::string& reason);
}  // namespace detail

}  // namespace cmg::solver
