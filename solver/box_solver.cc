#include "solver/box_solver.hh"

#include <chrono>
#include <cmath>
#include <stdexcept>

#include "solver/timer.hh"

namespace cmg::solver {

IterativeBoxSolver::IterativeBoxSolver(std::string name, const BoxConstrainedProblem& problem,
                                       std::unique_ptr<IterationStep> step, double setup_seconds)
    : name_(std::move(name)), problem_(problem), step_(std::move(step)) {
  setup_seconds_ = setup_seconds;
}

BoxSolveResult IterativeBoxSolver::solve(Vector& x, const BoxLoopOptions& options) {
  return solve_box_loop(*step_, problem_, x, options);
}

std::vector<std::pair<std::string, double>> IterativeBoxSolver::phase_seconds() const { return step_->phase_seconds(); }

PdasBoxSolver::PdasBoxSolver(const BoxConstrainedProblem& problem, std::vector<Matrix> prolongations,
                             PdasOptions options)
    : problem_(problem), pdas_(problem, std::move(prolongations), std::move(options)) {
  setup_seconds_ = pdas_.setup_seconds();
}

BoxSolveResult PdasBoxSolver::solve(Vector& x, const BoxLoopOptions& options) {
  pdas_.set_stop_criterion(options.loop.max_iterations, options.loop.tolerance);
  const Matrix& A = problem_.matrix();
  Vector e;
  auto monitor = [&](IterationRecord& rec, const Vector& xk) {
    if (options.reference) {
      e = xk - *options.reference;
      rec.error = std::sqrt(std::max(e.dot(A * e), 0.0));
    }
    if (options.loop.on_iteration) options.loop.on_iteration(rec);
  };
  last_ = pdas_.solve(x, monitor);
  BoxSolveResult out;
  static_cast<SolveResult&>(out) = last_;
  out.reason = std::string(solver::name(last_.stop)) + ": " + last_.reason;
  // Not monotone: count the energy increases with the loop's tolerance.
  for (std::size_t k = 1; k < last_.history.size(); ++k) {
    const double J0 = last_.history[k - 1].energy;
    if (last_.history[k].energy > J0 + options.energy_increase_tolerance * std::fabs(J0)) ++out.energy_increases;
  }
  if (options.reference) {
    std::vector<IterationRecord> h = last_.history;
    for (auto& r : h) r.norm = r.error;
    out.error_rate = asymptotic_rate(h);
  }
  return out;
}

namespace {

std::vector<std::string>& registered_names() {
  static std::vector<std::string> names{"tnnmg", "mmg", "pgs", "pdas-cholmod", "pdas-mg"};
  return names;
}

std::vector<std::pair<std::string, BoxSolverFactory>>& factories() {
  static std::vector<std::pair<std::string, BoxSolverFactory>> f;
  return f;
}

}  // namespace

void register_box_solver(const std::string& name, BoxSolverFactory factory) {
  for (auto& [n, f] : factories())
    if (n == name) {
      f = std::move(factory);
      return;
    }
  factories().emplace_back(name, std::move(factory));
  registered_names().push_back(name);
}

const std::vector<std::string>& box_solver_names() { return registered_names(); }

bool is_box_solver(const std::string& name) {
  for (const auto& n : box_solver_names())
    if (n == name) return true;
  return false;
}

namespace {

std::unique_ptr<IterationStep> make_step(const std::string& name, const BoxConstrainedProblem& problem,
                                         std::vector<Matrix> prolongations, const BoxSolverOptions& options) {
  if (name == "tnnmg") {
    auto t = std::make_unique<TNNMG>(problem, std::move(prolongations), options.tnnmg);
    if (options.smoother_diagonal) t->set_diagonal(*options.smoother_diagonal);
    if (options.linear_correction) t->set_linear_correction(options.linear_correction());
    return t;
  }
  if (name == "mmg") {
    auto m = std::make_unique<TruncatedMonotoneMultigrid>(problem, std::move(prolongations), options.mmg);
    if (options.smoother_diagonal) m->set_diagonal(*options.smoother_diagonal);
    return m;
  }
  auto g = std::make_unique<ProjectedBlockGaussSeidel>(problem, options.pgs);
  if (options.smoother_diagonal) g->set_diagonal(*options.smoother_diagonal);
  return g;
}

}  // namespace

std::unique_ptr<BoxSolver> make_box_solver(const std::string& name, const BoxConstrainedProblem& problem,
                                           std::vector<Matrix> prolongations, const BoxSolverOptions& options) {
  if (!is_box_solver(name)) {
    std::string known;
    for (const auto& n : box_solver_names()) known += (known.empty() ? "" : ", ") + n;
    throw std::invalid_argument("unknown box-constrained solver '" + name + "' (known: " + known + ")");
  }
  for (const auto& [n, factory] : factories())
    if (n == name) return factory(problem, std::move(prolongations), options);
  const auto t0 = Clock::now();
  if (name.rfind("pdas", 0) == 0) {
    PdasOptions po = options.pdas;
    po.inner = pdas_inner_from_name(name);
    return std::make_unique<PdasBoxSolver>(problem, std::move(prolongations), std::move(po));
  }
  auto step = make_step(name, problem, std::move(prolongations), options);
  return std::make_unique<IterativeBoxSolver>(name, problem, std::move(step), seconds_since(t0));
}

}  // namespace cmg::solver
