#include "solver/primal_dual_active_set.hh"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "solver/operator.hh"
#include "solver/timer.hh"

namespace cmg::solver {

namespace {

// splitmix64 finaliser: spreads dof indices over 64 bits, so that the sum
// over a set is a set hash independent of the order.
std::uint64_t mix(std::uint64_t z) {
  z += 0x9e3779b97f4a7c15ull;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
  return z ^ (z >> 31);
}

// Residual norms in the reasons span 1e-16 .. 1e9: std::to_string's fixed
// six decimals would print most of them as 0.000000.
std::string sci(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3e", v);
  return buf;
}

MultigridOptions multigrid_options(const PdasOptions& o, int block_size) {
  MultigridOptions m = o.linear;
  m.block_size = block_size;
  return m;
}

}  // namespace

const char* name(PdasOptions::Inner inner) { return inner == PdasOptions::Inner::cholmod ? "pdas-cholmod" : "pdas-mg"; }

PdasOptions::Inner pdas_inner_from_name(const std::string& name) {
  if (name == "pdas-cholmod") return PdasOptions::Inner::cholmod;
  if (name == "pdas-mg") return PdasOptions::Inner::multigrid;
  throw std::invalid_argument("unknown primal-dual active-set variant '" + name +
                              "' (expected pdas-cholmod or pdas-mg)");
}

const char* name(PdasStop stop) {
  switch (stop) {
    case PdasStop::converged:
      return "converged";
    case PdasStop::cycling:
      return "cycling";
    case PdasStop::max_steps:
      return "max_steps";
    case PdasStop::diverged:
      return "diverged";
    case PdasStop::stagnated:
      return "stagnated";
    case PdasStop::inner_failure:
      return "inner_failure";
  }
  return "?";
}

PrimalDualActiveSet::PrimalDualActiveSet(const BoxConstrainedProblem& problem, std::vector<Matrix> prolongations,
                                         PdasOptions options)
    : problem_(problem), options_(std::move(options)), direct_(options_.direct) {
  if (!(options_.c > 0.0) || !std::isfinite(options_.c))
    throw std::invalid_argument("PrimalDualActiveSet: c must be positive and finite, got " +
                                std::to_string(options_.c));
  if (options_.max_steps < 1 || options_.inexact_revisits < 1)
    throw std::invalid_argument("PrimalDualActiveSet: max_steps and inexact_revisits must be >= 1");
  const Matrix& A = problem.matrix();
  const int n = problem.size();
  const bool exact = options_.inner == PdasOptions::Inner::cholmod;
  diag_.resize(n);
  for (int i = 0; i < n; ++i) {
    int pos = -1;
    for (int k = A.outerIndexPtr()[i]; k < A.outerIndexPtr()[i + 1]; ++k)
      if (A.innerIndexPtr()[k] == i) pos = k;
    const double d = pos >= 0 ? A.valuePtr()[pos] : 0.0;
    const bool fixed = problem.fixed()[i];
    if (!fixed && !(d > 0.0))
      throw std::invalid_argument("PrimalDualActiveSet: diagonal entry of free dof " + std::to_string(i) + " is " +
                                  std::to_string(d) + ", A must be positive definite");
    if (exact && pos < 0)
      throw std::invalid_argument("PrimalDualActiveSet: no diagonal entry stored in row " + std::to_string(i) +
                                  " (pdas-cholmod keeps the pattern of A)");
    // Fixed rows of A may be anything (the solvers never read them); their
    // row in the reduced matrix only needs a positive scale.
    diag_[i] = d > 0.0 ? d : 1.0;
  }
  side_.assign(n, 0);
  masked_ = problem.fixed();
  const auto t0 = Clock::now();
  if (exact) {
    // One symbolic analysis of the pattern of A serves every active set: the
    // reduced matrices differ only in values (explicit zeros where rows and
    // columns are cut).
    reduced_ = A;
    if (!direct_.analyze(reduced_)) throw std::runtime_error("PrimalDualActiveSet: " + direct_.error());
  } else {
    mg_ = std::make_unique<LinearMultigrid>(A, problem.fixed(), std::move(prolongations),
                                            multigrid_options(options_, problem.block_size()));
  }
  setup_seconds_ = seconds_since(t0);
}

PrimalDualActiveSet::~PrimalDualActiveSet() = default;

void PrimalDualActiveSet::active_set(DofMask& active) const {
  active.assign(side_.size(), 0);
  for (size_t i = 0; i < side_.size(); ++i) active[i] = side_[i] != 0;
}

void PrimalDualActiveSet::predict(const Vector& x, const Vector& lambda, bool newton_multiplier,
                                  std::vector<signed char>& side) const {
  const Vector& lo = problem_.lower();
  const Vector& hi = problem_.upper();
  const DofMask& fixed = problem_.fixed();
  side.assign(x.size(), 0);
  for (long i = 0; i < x.size(); ++i) {
    if (fixed[i]) continue;
    // The multiplier of a Newton step vanishes on its inactive set; what
    // b − A x has there is the error of an inexact inner solve (round-off
    // for an exact one), and feeding it in flips dofs spuriously.
    const double li = newton_multiplier && side_[i] == 0 ? 0.0 : lambda[i];
    // Infinite bounds give ±inf here and never become active.
    const double ci = options_.c * diag_[i];
    if (li + ci * (x[i] - lo[i]) < 0.0)
      side[i] = -1;
    else if (li + ci * (x[i] - hi[i]) > 0.0)
      side[i] = 1;
  }
}

double PrimalDualActiveSet::kkt_norm(const Vector& x, const Vector& lambda) const {
  const Vector& lo = problem_.lower();
  const Vector& hi = problem_.upper();
  const DofMask& fixed = problem_.fixed();
  double sum = 0.0;
  for (long i = 0; i < x.size(); ++i) {
    if (fixed[i]) continue;
    const double ci = options_.c * diag_[i];
    const double f =
        lambda[i] - std::max(0.0, lambda[i] + ci * (x[i] - hi[i])) - std::min(0.0, lambda[i] + ci * (x[i] - lo[i]));
    sum += f * f;
  }
  return std::sqrt(sum);
}

std::uint64_t PrimalDualActiveSet::hash(const std::vector<signed char>& side) const {
  std::uint64_t h = 0;
  for (size_t i = 0; i < side.size(); ++i)
    if (side[i] != 0) h += mix(2 * static_cast<std::uint64_t>(i) + (side[i] > 0));
  return h;
}

void PrimalDualActiveSet::bound_values(Vector& w) const {
  const Vector& lo = problem_.lower();
  const Vector& hi = problem_.upper();
  w.setZero(problem_.size());
  for (int i = 0; i < problem_.size(); ++i) {
    if (problem_.fixed()[i] || side_[i] < 0)
      w[i] = lo[i];
    else if (side_[i] > 0)
      w[i] = hi[i];
  }
}

PrimalDualActiveSet::StepOutcome PrimalDualActiveSet::solve_exact(Vector& x, PdasStepInfo& info, PdasTimings& t) {
  const Matrix& A = problem_.matrix();
  const int n = problem_.size();
  auto t0 = Clock::now();
  // Reduced matrix in the pattern of A: rows and columns of masked dofs cut
  // (stored zeros), A_ii kept on their diagonal so that the scale of the
  // matrix, and CHOLMOD's relative pivot check, stay those of A.
  const int* outer = A.outerIndexPtr();
  const int* inner = A.innerIndexPtr();
  const double* a = A.valuePtr();
  double* r = reduced_.valuePtr();
  for (int i = 0; i < n; ++i)
    for (int k = outer[i]; k < outer[i + 1]; ++k) {
      const int j = inner[k];
      if (j == i)
        r[k] = masked_[i] ? diag_[i] : a[k];
      else
        r[k] = masked_[i] || masked_[j] ? 0.0 : a[k];
    }
  t.matrix += seconds_since(t0);

  t0 = Clock::now();
  const bool factorized = direct_.factorize(reduced_);
  info.factorization_seconds = seconds_since(t0);
  t.factorization += info.factorization_seconds;
  if (!factorized) return {false, "reduced system: " + direct_.error()};

  // rhs_I = b_I − A_IA x_A (and the lifted Dirichlet values), rhs_A = A_ii x_A.
  t0 = Clock::now();
  bound_values(w_);
  multiply(A, w_, rhs_);
  rhs_ = problem_.rhs() - rhs_;
  for (int i = 0; i < n; ++i)
    if (masked_[i]) rhs_[i] = diag_[i] * w_[i];
  direct_.solve(rhs_, y_);
  x = y_;
  for (int i = 0; i < n; ++i)
    if (masked_[i]) x[i] = w_[i];  // exactly on the bound, not up to round-off
  info.inner_seconds = seconds_since(t0);
  t.inner_solve += info.inner_seconds;
  return {};
}

PrimalDualActiveSet::StepOutcome PrimalDualActiveSet::solve_inexact(Vector& x, double target, PdasStepInfo& info,
                                                                    PdasTimings& t) {
  const int n = problem_.size();
  auto t0 = Clock::now();
  try {
    mg_->set_truncation(masked_, options_.truncation_update);
  } catch (const std::exception& e) {
    // Truncation can leave coarse basis functions linearly dependent on the
    // few free fine dofs (a singular coarsest matrix): the preconditioner is
    // unusable for this active set, and saying so is all that is honest.
    t.truncation += seconds_since(t0);
    return {false, std::string("truncated multigrid set-up failed: ") + e.what()};
  }
  t.truncation += seconds_since(t0);

  // Correction form from the current iterate with the active dofs moved to
  // their bounds: the inactive values are a warm start for CG.
  t0 = Clock::now();
  bound_values(w_);
  for (int i = 0; i < n; ++i)
    if (masked_[i]) x[i] = w_[i];
  problem_.residual(x, rhs_);
  for (int i = 0; i < n; ++i)
    if (masked_[i]) rhs_[i] = 0.0;
  StepOutcome out;
  out.inner_iterations = 0;
  const double r0 = rhs_.norm();
  if (r0 > target) {
    // The residual of the Newton system is b_I − (A x)_I = λ_I of the new
    // iterate: ‖r_I‖ ≤ η_k ‖F_{k−1}‖ is the inexact Newton condition.
    CgOptions cg = options_.cg;
    cg.tolerance = target / r0;
    const TruncatedOperator op(problem_.matrix(), masked_);  // the reduced Newton matrix A_II
    y_.setZero(n);
    SolveResult r;
    try {
      r = pcg(op, rhs_, y_, mg_.get(), cg);
    } catch (const std::exception& e) {  // e.g. a coarse solve after a failed set-up
      return {false, std::string("inner CG failed: ") + e.what()};
    }
    out.inner_iterations = r.iterations;
    if (!r.converged) {
      const bool hit_limit = r.iterations >= cg.max_iterations && std::isfinite(r.final_norm);
      if (!hit_limit) {
        out.ok = false;
        out.error = "inner CG failed: " + r.reason;
      }
      out.inner_converged = false;
    }
    if (out.ok) x += y_;
  }
  info.inner_converged = out.inner_converged;
  info.inner_seconds = seconds_since(t0);
  t.inner_solve += info.inner_seconds;
  return out;
}

void PrimalDualActiveSet::set_stop_criterion(int max_steps, double tolerance) {
  if (max_steps < 1) throw std::invalid_argument("PrimalDualActiveSet: max_steps must be >= 1");
  if (!(tolerance >= 0.0)) throw std::invalid_argument("PrimalDualActiveSet: tolerance must be >= 0");
  options_.max_steps = max_steps;
  options_.tolerance = tolerance;
}

// The state of one solve() that its steps share.
struct PrimalDualActiveSet::SolveState {
  SolveState(PdasResult& r, const Monitor& m) : res(r), monitor(m) {}
  PdasResult& res;
  const Monitor& monitor;
  Vector lambda;             // b − A x of the current iterate
  double s = 0.0;            // the scale of the tolerance (PdasOptions::tolerance)
  double f = 0.0, f0 = 0.0;  // ‖F(x_k)‖ and ‖F(x_0)‖
  double f_prev = 0.0, eta_prev = 0.0;
  // Active sets seen so far: hash → (first step, revisits). A 64-bit
  // collision would be needed to report a cycle that is not one.
  std::unordered_map<std::uint64_t, std::pair<int, int>> seen;
  std::vector<signed char> next;           // the predicted sides
  long changes = 0, lower = 0, upper = 0;  // of `next`: dofs changing side, |A_lo|, |A_hi|
};

// Fixed dofs to their values, the scale s, the KKT residual of the initial
// guess and history row 0.
void PrimalDualActiveSet::begin_solve(Vector& x, SolveState& st) {
  const int n = problem_.size();
  const DofMask& fixed = problem_.fixed();
  for (int i = 0; i < n; ++i)
    if (fixed[i]) x[i] = problem_.lower()[i];
  side_.assign(n, 0);
  masked_ = fixed;
  // s = ‖(b − A x_D)_free‖: the load seen by the free dofs.
  bound_values(w_);
  problem_.residual(w_, rhs_);
  double s = 0.0;
  for (int i = 0; i < n; ++i)
    if (!fixed[i]) s += rhs_[i] * rhs_[i];
  s = std::sqrt(s);

  problem_.residual(x, st.lambda);
  st.f = kkt_norm(x, st.lambda);
  st.f0 = st.f;
  if (!(s > 0.0) || (options_.relative_to_initial && st.f > 0.0)) s = st.f > 0.0 ? st.f : 1.0;
  st.s = s;
  st.res.scale = s;
  st.eta_prev = options_.forcing_max;
  record_row(0, x, -1, -1, -1, st);
  if (!std::isfinite(st.f)) {
    st.res.stop = PdasStop::diverged;
    st.res.reason = "KKT residual of the initial guess is not finite (NaN or inf in b, A or x)";
  }
}

void PrimalDualActiveSet::record_row(int k, const Vector& x, long active, long changes, long inner,
                                     SolveState& st) const {
  const std::vector<IterationRecord>& history = st.res.history;
  IterationRecord rec;
  rec.iteration = k;
  rec.norm = st.f / st.s;
  rec.rate = history.empty() || history.back().norm == 0.0 ? 0.0 : rec.norm / history.back().norm;
  rec.energy = -0.5 * x.dot(problem_.rhs() + st.lambda);  // J = ½xᵀAx − bᵀx with Ax = b − λ
  rec.active = active;
  rec.active_changes = changes;
  rec.inner_iterations = inner;
  if (st.monitor) st.monitor(rec, x);
  st.res.history.push_back(rec);
}

// The stop tests before step k on the predicted set: convergence,
// stagnation, the step limit, cycling. True (stop and reason set) to stop.
bool PrimalDualActiveSet::stop_before_step(int k, SolveState& st) const {
  PdasResult& res = st.res;
  const bool exact = options_.inner == PdasOptions::Inner::cholmod;
  const double rel = st.f / st.s;
  const std::string state = "‖F‖/s = " + sci(rel) + ", " + std::to_string(st.changes) + " dofs would change side";
  if (k > 1 && st.changes == 0 && rel <= options_.tolerance) {
    res.stop = PdasStop::converged;
    res.reason =
        "active set unchanged and KKT residual ‖F‖/s = " + sci(rel) + " <= tolerance " + sci(options_.tolerance);
    return true;
  }
  if (k > 1 && st.changes == 0 && exact) {
    // The next exact solve would reproduce x: no progress possible.
    res.stop = PdasStop::stagnated;
    res.reason = "active set unchanged but KKT residual ‖F‖/s = " + sci(rel) +
                 " above tolerance (reduced system solved too inaccurately)";
    return true;
  }
  if (k > options_.max_steps) {
    res.stop = PdasStop::max_steps;
    res.reason = "maximum number of steps (" + std::to_string(options_.max_steps) + ") reached, " + state;
    return true;
  }
  // An unchanged set (inexact solves) continues the same Newton step; any
  // other set that was seen before means the iteration goes round.
  if (st.changes == 0 && k != 1) return false;
  auto [it, inserted] = st.seen.try_emplace(hash(st.next), k, 0);
  if (inserted || !(exact || ++it->second.second >= options_.inexact_revisits)) return false;
  res.stop = PdasStop::cycling;
  res.cycle_first_step = it->second.first;
  res.reason = "cycling: the active set of step " + std::to_string(k) + " equals that of step " +
               std::to_string(it->second.first) + " (" + state + ")";
  return true;
}

double eisenstat_walker_forcing(int k, double f, double f_prev, double eta_prev, bool set_changed, double forcing_max,
                                double gamma, double exponent) {
  double eta = forcing_max;
  if (k > 1 && f_prev > 0.0) {
    eta = gamma * std::pow(f / f_prev, exponent);
    const double safeguard = gamma * std::pow(eta_prev, exponent);
    if (safeguard > 0.1) eta = std::max(eta, safeguard);
    eta = std::min(eta, forcing_max);
  }
  if (k > 1 && !set_changed) eta = 0.0;
  return eta;
}

// η_k of the inexact inner solve of step k (PdasOptions::forcing_max).
double PrimalDualActiveSet::forcing_term(int k, SolveState& st) const {
  st.eta_prev = eisenstat_walker_forcing(k, st.f, st.f_prev, st.eta_prev, st.changes != 0, options_.forcing_max,
                                         options_.forcing_gamma, options_.forcing_exponent);
  return st.eta_prev;
}

// Step k on the predicted set: the reduced solve, the new multiplier and
// KKT residual, history row k. False (stop and reason set) on an inner
// failure or divergence.
bool PrimalDualActiveSet::take_step(int k, Vector& x, SolveState& st) {
  PdasResult& res = st.res;
  const int n = problem_.size();
  const bool exact = options_.inner == PdasOptions::Inner::cholmod;
  side_.swap(st.next);
  for (int i = 0; i < n; ++i) masked_[i] = problem_.fixed()[i] || side_[i] != 0;

  PdasStepInfo info;
  info.lower = st.lower;
  info.upper = st.upper;
  StepOutcome out;
  if (exact) {
    out = solve_exact(x, info, res.timings);
  } else {
    const double eta = forcing_term(k, st);
    info.forcing = eta;
    const double target = std::max(eta * st.f, 0.1 * options_.tolerance * st.s);
    out = solve_inexact(x, target, info, res.timings);
    res.inner_iterations += out.inner_iterations;
    res.inner_not_converged += !out.inner_converged;
  }
  if (!out.ok) {
    res.stop = PdasStop::inner_failure;
    res.reason = "step " + std::to_string(k) + ": " + out.error;
    return false;
  }
  problem_.residual(x, st.lambda);
  st.f_prev = st.f;
  st.f = kkt_norm(x, st.lambda);
  res.iterations = k;
  info.infeasibility = problem_.infeasibility(x);
  record_row(k, x, st.lower + st.upper, st.changes, exact ? -1 : out.inner_iterations, st);
  res.steps.push_back(info);
  if (!std::isfinite(st.f) || st.f > options_.divergence_factor * std::max(st.s, st.f0)) {
    res.stop = PdasStop::diverged;
    res.reason = "diverged at step " + std::to_string(k) + ": ‖F‖/s = " + sci(st.f / st.s);
    return false;
  }
  return true;
}

PdasResult PrimalDualActiveSet::solve(Vector& x, const Monitor& monitor) {
  const auto t_start = Clock::now();
  const int n = problem_.size();
  if (x.size() != n)
    throw std::invalid_argument("PrimalDualActiveSet::solve: x has " + std::to_string(x.size()) +
                                " entries, the problem " + std::to_string(n));
  PdasResult res;
  SolveState st(res, monitor);
  begin_solve(x, st);
  for (int k = 1; res.reason.empty(); ++k) {
    predict(x, st.lambda, k > 1, st.next);
    st.changes = st.lower = st.upper = 0;
    for (int i = 0; i < n; ++i) {
      st.changes += st.next[i] != side_[i];
      st.lower += st.next[i] < 0;
      st.upper += st.next[i] > 0;
    }
    if (stop_before_step(k, st) || !take_step(k, x, st)) break;
  }
  res.converged = res.stop == PdasStop::converged;
  res.initial_norm = res.history.front().norm;
  res.final_norm = res.history.back().norm;
  res.rate = asymptotic_rate(res.history);
  res.infeasibility = problem_.infeasibility(x);
  res.timings.total = seconds_since(t_start);
  return res;
}

}  // namespace cmg::solver
