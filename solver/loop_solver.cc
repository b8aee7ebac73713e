#include "solver/loop_solver.hh"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "solver/linear_multigrid.hh"
#include "solver/operator.hh"

namespace cmg::solver {

double EnergyNorm::inner(const Vector& v, const Vector& w) const {
  const int n = static_cast<int>(A_.rows());
  const int* o = A_.outerIndexPtr();
  const int* c = A_.innerIndexPtr();
  const double* a = A_.valuePtr();
  double s = 0.0;
  for (int i = 0; i < n; ++i) {
    double t = 0.0;
    for (int k = o[i]; k < o[i + 1]; ++k) t += a[k] * w[c[k]];
    s += v[i] * t;
  }
  return s;
}

double EnergyNorm::operator()(const Vector& v) const {
  const double s = inner(v, v);
  if (std::isnan(s)) return s;
  return std::sqrt(std::max(s, 0.0));  // tiny negative values are round-off
}

double EnergyLoopNorm::diff(const Vector& x_old, const Vector& x) {
  d_ = x - x_old;
  return norm_(d_);
}

void IncrementalEnergyNorm::start(const Vector& x0) { multiply(A_, x0, Ax_); }

double IncrementalEnergyNorm::diff(const Vector& x_old, const Vector& x) {
  Ax_old_.swap(Ax_);
  multiply(A_, x, Ax_);
  return correction(x_old, x);
}

double IncrementalEnergyNorm::diff(const Vector& x_old, const Vector& x, const Vector& Ax) {
  Ax_old_.swap(Ax_);
  Ax_ = Ax;
  return correction(x_old, x);
}

// ‖x − x_old‖²_A = (x − x_old)ᵀ(Ax − Ax_old): no extra matrix-vector product.
double IncrementalEnergyNorm::correction(const Vector& x_old, const Vector& x) const {
  const double c2 = (x - x_old).dot(Ax_ - Ax_old_);
  if (std::isnan(c2)) return c2;
  return std::sqrt(std::max(c2, 0.0));
}

double IncrementalEnergyNorm::distance(const Vector& x, const Vector& y) const {
  const Vector d = x - y;
  Vector Ad;
  multiply(A_, d, Ad);
  return std::sqrt(std::max(d.dot(Ad), 0.0));
}

double IncrementalEnergyNorm::norm(const Vector& x) { return std::sqrt(std::max(x.dot(Ax_), 0.0)); }

void LinearMultigridStep::iterate(Vector& x) { mg_.cycle(b_, x); }

namespace detail {

void print_record(const IterationRecord& r, bool header) {
  if (header)
    std::printf("%6s %14s %10s %16s %14s %8s %8s\n", "iter", "norm", "rate", "energy", "error", "active", "changes");
  std::printf("%6d %14.6e %10.4f %16.8e %14.6e %8ld %8ld\n", r.iteration, r.norm, r.rate, r.energy, r.error, r.active,
              r.active_changes);
}

bool correction_converged(const LoopOptions& options, int k, double norm, double first_norm, double iterate_norm,
                          std::string& reason) {
  if (options.relative_to_iterate) {
    if (norm > options.tolerance * iterate_norm) return false;
    reason =
        "relative correction " + scientific(norm / iterate_norm) + " <= tolerance " + scientific(options.tolerance);
    return true;
  }
  if (k <= 1 || norm > options.tolerance * first_norm) return false;
  reason = "correction norm reduced to " + scientific(norm / first_norm) + " <= tolerance " +
           scientific(options.tolerance) + " of the first";
  return true;
}

std::string describe_stop(int iterations, int max_iterations) {
  return "maximum number of iterations (" + std::to_string(max_iterations) + ") reached";
}

}  // namespace detail

namespace {

std::string default_breakdown_reason(const IterationRecord& rec, const Vector&) {
  const bool in_norm = !std::isfinite(rec.norm);
  const double v = in_norm ? rec.norm : rec.energy;
  return std::string(in_norm ? "correction norm" : "energy") + " is " + (std::isnan(v) ? "NaN" : "infinite") +
         " at iteration " + std::to_string(rec.iteration);
}

}  // namespace

LoopSolver::LoopSolver(IterationStep& step, LoopNorm& norm, LoopOptions options)
    : step_(step), norm_(norm), options_(std::move(options)), breakdown_reason_(default_breakdown_reason) {}

void LoopSolver::add_monitor(LoopMonitor& monitor) { monitors_.push_back(&monitor); }

IterationRecord LoopSolver::measure(int k, const Vector& x_old, const Vector& x, const SolveResult& result) {
  IterationRecord rec;
  rec.iteration = k;
  const Vector* Ax = step_.product();
  rec.norm = Ax ? norm_.diff(x_old, x, *Ax) : norm_.diff(x_old, x);
  rec.rate = result.history.empty() || result.history.back().norm == 0.0 ? 0.0 : rec.norm / result.history.back().norm;
  const LoopState state{k, x, &x_old, norm_.product()};
  for (LoopMonitor* m : monitors_) m->observe(state, rec);
  return rec;
}

// The stop tests after a stored row, in the order NaN/inf, exact zero,
// tolerance; true (and the reason set) when the loop ends here.
bool LoopSolver::stop(const IterationRecord& rec, const Vector& x, SolveResult& result) {
  const int k = rec.iteration;
  if (!std::isfinite(rec.norm) || !std::isfinite(rec.energy)) {
    broke_down_ = true;
    result.reason = breakdown_reason_(rec, x);
    return true;
  }
  if (rec.norm == 0.0) {
    result.converged = true;
    result.reason = "correction is exactly zero at iteration " + std::to_string(k);
    return true;
  }
  if (options_.discretization_stop) return discretization_converged(rec, x, result);
  const double iterate_norm = options_.relative_to_iterate ? norm_.norm(x) : 0.0;
  result.converged =
      detail::correction_converged(options_, k, rec.norm, result.initial_norm, iterate_norm, result.reason);
  return result.converged;
}

// ρ/(1−ρ)·‖x_k − x_{k−1}‖ bounds ‖x* − x_k‖ for a contraction of rate ρ;
// ‖x_k − x_0‖ is measured with the kept A x_0 where the norm keeps A x_k
// (no extra product), else by the norm's distance().
bool LoopSolver::discretization_converged(const IterationRecord& rec, const Vector& x, SolveResult& result) {
  const auto& h = result.history;
  const int k = rec.iteration;
  if (k < 2) return false;
  const double rho = std::max({rec.rate, k >= 3 ? h[h.size() - 2].rate : 0.0, options_.discretization_rate_floor});
  if (!(rho < 1.0)) return false;
  double eta = 0.0;
  if (const Vector* Ax = norm_.product(); Ax && Ax0_.size() == x.size())
    eta = std::sqrt(std::max((x - x0_).dot(*Ax - Ax0_), 0.0));
  else
    eta = norm_.distance(x, x0_);
  const double algebraic = rho / (1.0 - rho) * rec.norm;
  if (algebraic > options_.discretization_fraction * eta) return false;
  result.converged = true;
  result.reason = "algebraic error estimate " + scientific(algebraic) + " (rate " + scientific(rho) +
                  ") <= " + scientific(options_.discretization_fraction) + " of the discretization error estimate " +
                  scientific(eta);
  return true;
}

SolveResult LoopSolver::solve(Vector& x) {
  broke_down_ = false;
  SolveResult result;
  norm_.start(x);
  if (options_.discretization_stop) {
    x0_ = x;
    if (const Vector* Ax0 = norm_.product())
      Ax0_ = *Ax0;
    else
      Ax0_.resize(0);
  }
  const LoopState initial{0, x, nullptr, norm_.product()};
  for (LoopMonitor* m : monitors_) m->start(initial);
  Vector x_old;
  for (int k = 1; k <= options_.max_iterations; ++k) {
    x_old = x;
    step_.iterate(x);
    const IterationRecord rec = measure(k, x_old, x, result);
    result.history.push_back(rec);
    result.iterations = k;
    if (options_.on_iteration)
      options_.on_iteration(rec);
    else if (options_.verbose)
      detail::print_record(rec, k == 1);
    if (k == 1) result.initial_norm = rec.norm;
    result.final_norm = rec.norm;
    if (stop(rec, x, result)) break;
  }
  if (!result.converged && !broke_down_)
    result.reason = detail::describe_stop(result.iterations, options_.max_iterations);
  result.rate = asymptotic_rate(result.history);
  return result;
}

SolveResult solve_loop(IterationStep& step, Vector& x, const EnergyNorm& norm, const LoopOptions& options) {
  EnergyLoopNorm loop_norm(norm);
  LoopSolver loop(step, loop_norm, options);
  return loop.solve(x);
}

}  // namespace cmg::solver
