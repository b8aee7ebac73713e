#include "solver/tnnmg.hh"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "solver/timer.hh"

namespace cmg::solver {

namespace {

MultigridOptions inner_options(const TnnmgOptions& o, int block_size) {
  MultigridOptions m = o.linear;
  m.block_size = block_size;
  // CG inside the cycle makes it a (slightly) nonlinear preconditioner,
  // which the outer CG of the pcg correction would not tolerate.
  m.coarse_solver.stale_factor_steps =
      o.linear_correction == TnnmgOptions::LinearCorrection::cycles ? o.coarse_cg_steps : 0;
  return m;
}

std::unique_ptr<LinearCorrection> builtin_correction(const TnnmgOptions& o) {
  if (o.linear_correction == TnnmgOptions::LinearCorrection::pcg)
    return std::make_unique<PcgCorrection>(o.linear_cycles);
  return std::make_unique<MultigridCycleCorrection>(o.linear_cycles);
}

}  // namespace

TNNMG::TNNMG(const BoxConstrainedProblem& problem, std::vector<Matrix> prolongations, TnnmgOptions options)
    : problem_(problem),
      options_(options),
      mg_(problem.matrix(), problem.fixed(), std::move(prolongations), inner_options(options, problem.block_size())),
      D_(problem.matrix(), problem.block_size()),
      truncated_(problem.matrix(), mg_.hierarchy().mask(mg_.hierarchy().finest())) {
  frozen_.assign(problem.size(), 0);
  if (options_.linear_cycles < 1) throw std::invalid_argument("TNNMG: linear_cycles < 1");
  if (options_.coarse_cg_steps < 0) throw std::invalid_argument("TNNMG: coarse_cg_steps < 0");
  if (options_.linear_correction == TnnmgOptions::LinearCorrection::pcg &&
      (options_.linear.smoother != SweepDirection::symmetric ||
       options_.linear.pre_smoothing != options_.linear.post_smoothing))
    throw std::invalid_argument(
        "TNNMG: the pcg linear correction needs a symmetric cycle (symmetric smoother, pre = post smoothing)");
  correction_ = builtin_correction(options_);
}

void TNNMG::set_diagonal(BlockDiagonal D) {
  if (D.block_size() != problem_.block_size() || D.size() != problem_.size())
    throw std::invalid_argument("TNNMG::set_diagonal: " + std::to_string(D.n_blocks()) + " blocks of size " +
                                std::to_string(D.block_size()) + " for a problem of " +
                                std::to_string(problem_.size()) + " dofs in blocks of " +
                                std::to_string(problem_.block_size()));
  D_ = std::move(D);
}

void TNNMG::set_linear_correction(std::unique_ptr<LinearCorrection> correction) {
  if (!correction) throw std::invalid_argument("TNNMG::set_linear_correction: null correction");
  correction_ = std::move(correction);
  mg_.set_stale_factor_steps(0);  // a correction of its own may need the cycle to be a fixed linear map
}

void TNNMG::smooth(Vector& x, int sweeps) {
  for (int s = 0; s < sweeps; ++s)
    projected_block_gauss_seidel_sweep(problem_.block_size(), problem_.matrix(), problem_.rhs(), x, D_,
                                       problem_.lower(), problem_.upper(), options_.smoother);
}

// Truncation: GS puts constrained dofs exactly on their bounds.
void TNNMG::truncate(const Vector& x) {
  problem_.active_set(x, frozen_);
  info_.frozen = std::count(frozen_.begin(), frozen_.end(), 1);
  mg_.set_truncation(frozen_, options_.truncation_update);
}

// The linear correction c for the truncated problem Â c = r̂ (r̂ = 0 on
// frozen and fixed dofs; the correction never changes c there).
void TNNMG::correct(const Vector& x) {
  const long n = problem_.size();
  multiply(problem_.matrix(), x, Ax_);  // kept: A x after the line search for the loop's norm
  r_ = problem_.rhs() - Ax_;
  const DofMask& mask = mg_.hierarchy().mask(mg_.hierarchy().finest());
  for (long i = 0; i < n; ++i)
    if (mask[i]) r_[i] = 0.0;
  c_.setZero(n);
  const TruncatedLinearSystem system{truncated_, mask, mg_};
  correction_->compute(system, r_, c_);
}

// Projection onto the defect box, the largest feasible step and the exact
// line search: J(x + αc) = J(x) − α rᵀc + ½ α² cᵀAc.
void TNNMG::line_search(Vector& x) {
  const Vector& lo = problem_.lower();
  const Vector& hi = problem_.upper();
  const long n = problem_.size();
  double alpha_max = std::numeric_limits<double>::infinity();
  for (long i = 0; i < n; ++i) {
    c_[i] = std::clamp(c_[i], lo[i] - x[i], hi[i] - x[i]);
    if (c_[i] > 0.0)
      alpha_max = std::min(alpha_max, (hi[i] - x[i]) / c_[i]);
    else if (c_[i] < 0.0)
      alpha_max = std::min(alpha_max, (lo[i] - x[i]) / c_[i]);
  }
  multiply(problem_.matrix(), c_, Ac_);
  const double curvature = c_.dot(Ac_), slope = r_.dot(c_);
  double alpha = 0.0;
  if (curvature > 0.0 && slope > 0.0) alpha = std::min(slope / curvature, alpha_max);
  info_.step = alpha;
  info_.max_step = alpha_max;
  if (alpha > 0.0) {
    x += alpha * c_;
    Ax_ += alpha * Ac_;
    problem_.project(x);  // round-off only: the step is feasible
  }
}

void TNNMG::iterate(Vector& x) {
  has_product_ = false;
  auto t0 = Clock::now();
  smooth(x, options_.pre_smoothing);
  info_.smoothing_seconds = seconds_since(t0);
  t0 = Clock::now();
  truncate(x);
  info_.truncation_seconds = seconds_since(t0);
  t0 = Clock::now();
  correct(x);
  info_.linear_seconds = seconds_since(t0);
  t0 = Clock::now();
  line_search(x);
  has_product_ = true;
  info_.line_search_seconds = seconds_since(t0);
  t0 = Clock::now();
  smooth(x, options_.post_smoothing);
  info_.smoothing_seconds += seconds_since(t0);
  totals_.smoothing += info_.smoothing_seconds;
  totals_.linear += info_.linear_seconds;
  totals_.truncation += info_.truncation_seconds;
  totals_.line_search += info_.line_search_seconds;
  ++totals_.iterations;
}

std::vector<std::pair<std::string, double>> TNNMG::phase_seconds() const {
  return {{"smoothing", totals_.smoothing},
          {"linear_cycle", totals_.linear},
          {"truncation", totals_.truncation},
          {"truncation_coarse_factorization", mg_.timings().coarse_refactorization_seconds},
          {"truncation_coarse_cg", mg_.timings().stale_coarse_seconds},
          {"line_search", totals_.line_search}};
}

}  // namespace cmg::solver
