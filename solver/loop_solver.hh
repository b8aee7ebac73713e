// The iteration-step / solver-loop / norm split of dune-solvers (Gräser,
// Sander; dune-solvers' LoopSolver, IterationStep, Norm): an IterationStep
// performs one sweep or cycle; one LoopSolver iterates it, measures each
// correction in a LoopNorm (EnergyNorm), applies the stop criterion, stops on
// a NaN or infinity, and hands every history row to a list of LoopMonitors,
// which add their columns (energy and monotonicity violations, active set and
// its changes, error to a reference: solver/loop_monitors.hh). solve_loop()
// and solve_box_loop() (box_loop.hh) are this loop with fixed parts.
#pragma once

#include <functional>
#include <string>
#include <utility>
#include <vector>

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
  /// Wall time of the method's named phases, summed over all iterations so
  /// far (for reports); empty if the method does not time them.
  virtual std::vector<std::pair<std::string, double>> phase_seconds() const { return {}; }
  /// A x of the iterate iterate() just returned, if the step has it without
  /// a product of its own (TNNMG: b − r + α A c from its residual and its
  /// line search), else null. Norms that keep A x take it instead of
  /// multiplying (IncrementalEnergyNorm: one product per iteration saved).
  virtual const Vector* product() const { return nullptr; }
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
  /// Nested iteration, full-multigrid style (Bornemann & Deuflhard's cascadic
  /// stop): instead of `tolerance`, stop as soon as the algebraic error
  /// estimate ρ/(1−ρ)·‖x_k − x_{k−1}‖ is at most discretization_fraction · η_k,
  /// where η_k = ‖x_k − x_0‖ (x_0 the prolongated coarser solution) estimates
  /// the discretization error of the coarser level, hence (up to the factor
  /// ‖u − u_{l−1}‖/‖u − u_l‖, √3 for first order in 2D) that of this one.
  /// ρ is the larger of the last two measured rates, at least
  /// discretization_rate_floor (a lucky small ratio must not stop early); no
  /// stop before iteration 2 (no rate yet) nor while ρ ≥ 1. Only meaningful
  /// with a start x_0 from the coarser level: the coarsest level is the
  /// caller's business (a fixed tolerance).
  bool discretization_stop = false;
  double discretization_fraction = 0.1;
  double discretization_rate_floor = 0.1;
  bool verbose = false;                                      ///< print a table to stdout when no on_iteration is set
  std::function<void(const IterationRecord&)> on_iteration;  ///< table line printer, set by apps
};

/// What a LoopNorm and the LoopMonitors see of the loop: the iterate x_k
/// after iteration k (k = 0: the start vector, before the first iteration),
/// the previous iterate, and A x_k if the loop's norm keeps it (so that a
/// monitor needs no product of its own), else null.
struct LoopState {
  int iteration = 0;
  const Vector& x;
  const Vector* previous = nullptr;  ///< x_{k−1}; null at k = 0
  const Vector* product = nullptr;   ///< A x_k, or null
};

/// The norm the loop measures corrections in (dune-solvers' Norm, whose
/// `diff` may be computed differently from the norm of a difference).
/// Stateful: start() and diff() are called in the order of the iterates.
class LoopNorm {
 public:
  virtual ~LoopNorm() = default;
  /// Before the first iteration, with the start vector.
  virtual void start(const Vector& x0) {}
  /// ‖x − x_old‖ for the iteration x_old → x.
  virtual double diff(const Vector& x_old, const Vector& x) = 0;
  /// The same, given Ax = A x of the new iterate (IterationStep::product).
  /// Norms that keep A x use it; the others ignore it.
  virtual double diff(const Vector& x_old, const Vector& x, const Vector& Ax) { return diff(x_old, x); }
  /// ‖x‖ of the iterate last passed to diff() (the relative_to_iterate criterion).
  virtual double norm(const Vector& x) = 0;
  /// A x of the iterate last passed to start() or diff(), if this norm keeps it.
  virtual const Vector* product() const { return nullptr; }
  /// ‖x − y‖, without touching the state (the discretization stop's ‖x_k − x_0‖).
  virtual double distance(const Vector& x, const Vector& y) const = 0;
};

/// The energy norm of the difference: one product per iteration, for
/// the correction, and one more for ‖x‖ under relative_to_iterate. The
/// EnergyNorm is lent.
class EnergyLoopNorm : public LoopNorm {
 public:
  explicit EnergyLoopNorm(const EnergyNorm& norm) : norm_(norm) {}
  explicit EnergyLoopNorm(EnergyNorm&&) = delete;  // would dangle
  double diff(const Vector& x_old, const Vector& x) override;
  double norm(const Vector& x) override { return norm_(x); }
  double distance(const Vector& x, const Vector& y) const override { return norm_(x - y); }

 private:
  const EnergyNorm& norm_;
  Vector d_;
};

/// The energy norm that keeps A x of the iterate: one product per
/// iteration gives the correction ‖x − x_old‖²_A = (x − x_old)ᵀ(Ax − Ax_old),
/// ‖x‖_A, and A x for the monitors (the energy J, the error to a reference).
/// A is lent.
class IncrementalEnergyNorm : public LoopNorm {
 public:
  explicit IncrementalEnergyNorm(const Matrix& A) : A_(A) {}
  explicit IncrementalEnergyNorm(Matrix&&) = delete;  // would dangle
  void start(const Vector& x0) override;
  double diff(const Vector& x_old, const Vector& x) override;
  double diff(const Vector& x_old, const Vector& x, const Vector& Ax) override;
  double norm(const Vector& x) override;
  const Vector* product() const override { return &Ax_; }
  double distance(const Vector& x, const Vector& y) const override;

 private:
  double correction(const Vector& x_old, const Vector& x) const;

  const Matrix& A_;
  Vector Ax_, Ax_old_;
};

/// Watches the loop: adds its columns to each history row (or keeps its own
/// record). Called after the norm's column, before the row is stored and
/// printed, in the order the monitors were added.
class LoopMonitor {
 public:
  virtual ~LoopMonitor() = default;
  /// Once per solve, with the start vector (state.iteration = 0).
  virtual void start(const LoopState& state) {}
  /// After iteration state.iteration: fill the columns this monitor owns.
  virtual void observe(const LoopState& state, IterationRecord& record) = 0;
};

/// The one solver loop. Iterates `step` until the norm of the correction
/// drops below tolerance · (first correction norm) (or · ‖x_k‖ with
/// relative_to_iterate), the correction is exactly zero, or max_iterations.
/// History row k: iteration k, norm = ‖x_k − x_{k−1}‖, rate = norm / previous
/// norm, the monitors' columns. A NaN or infinite norm or energy column stops
/// the loop (not converged, the reason says so; broke_down() is true).
///
/// Ownership: the step, the norm and the monitors are lent and must outlive
/// the loop; the options are copied. Reusable: each solve() starts afresh.
class LoopSolver {
 public:
  /// What the result says when the loop stops on a NaN or infinity.
  using BreakdownReason = std::function<std::string(const IterationRecord& record, const Vector& x)>;

  LoopSolver(IterationStep& step, LoopNorm& norm, LoopOptions options = {});
  LoopSolver(IterationStep&, LoopNorm&&, LoopOptions = {}) = delete;  // would dangle
  void add_monitor(LoopMonitor& monitor);
  void add_monitor(LoopMonitor&&) = delete;  // would dangle
  /// Replaces the default breakdown reason ("correction norm is NaN at iteration k").
  void set_breakdown_reason(BreakdownReason reason) { breakdown_reason_ = std::move(reason); }

  /// Iterates from x; on return x is the last iterate, converged or not.
  SolveResult solve(Vector& x);
  /// Whether the last solve stopped on a NaN or infinity.
  bool broke_down() const { return broke_down_; }
  const LoopOptions& options() const { return options_; }

 private:
  IterationRecord measure(int k, const Vector& x_old, const Vector& x, const SolveResult& result);
  bool stop(const IterationRecord& rec, const Vector& x, SolveResult& result);
  bool discretization_converged(const IterationRecord& rec, const Vector& x, SolveResult& result);

  IterationStep& step_;
  LoopNorm& norm_;
  LoopOptions options_;
  std::vector<LoopMonitor*> monitors_;
  BreakdownReason breakdown_reason_;
  bool broke_down_ = false;
  Vector x0_, Ax0_;  // the start and A x_0 (discretization stop)
};

/// The loop with the energy norm of the difference and no monitors: history
/// rows iteration, norm, rate.
SolveResult solve_loop(IterationStep& step, Vector& x, const EnergyNorm& norm, const LoopOptions& options);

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
/// The reason of a loop that ran out of iterations.
std::string describe_stop(int iterations, int max_iterations);
/// The correction test shared by the solver loops: true (and `reason` set)
/// when the k-th correction norm meets options.tolerance, relative to the
/// first correction or (relative_to_iterate) to `iterate_norm` = ‖x_k‖_A.
bool correction_converged(const LoopOptions& options, int k, double norm, double first_norm, double iterate_norm,
                          std::string& reason);
}  // namespace detail

}  // namespace cmg::solver
