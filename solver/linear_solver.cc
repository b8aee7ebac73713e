#include "solver/linear_solver.hh"

#include <stdexcept>

#include "solver/cg.hh"
#include "solver/direct_solver.hh"
#include "solver/loop_solver.hh"
#include "solver/timer.hh"

namespace cmg::solver {

const std::vector<std::string>& linear_solver_names() {
  static const std::vector<std::string> names{"mg", "mg-cg", "direct"};
  return names;
}

bool is_linear_solver(const std::string& name) {
  for (const auto& n : linear_solver_names())
    if (n == name) return true;
  return false;
}

namespace {

LinearSolveOutcome solve_direct(const Matrix& A, const Vector& b, Vector& x) {
  LinearSolveOutcome out;
  auto t0 = Clock::now();
  DirectSolver direct;
  if (!direct.compute(A)) throw std::runtime_error("the direct solver failed: " + direct.error());
  out.setup_seconds = seconds_since(t0);
  t0 = Clock::now();
  direct.solve(b, x);
  out.solve_seconds = seconds_since(t0);
  out.result.converged = true;
  out.result.iterations = 1;
  out.result.reason = "direct solve";
  return out;
}

}  // namespace

LinearSolveOutcome solve_linear(const std::string& name, const Matrix& A, const Vector& b, const DofMask& fixed,
                                std::vector<Matrix> prolongations, int block_size, Vector& x,
                                const LinearSolveOptions& options) {
  if (!is_linear_solver(name))
    throw std::invalid_argument("unknown linear solver '" + name + "' (known: mg, mg-cg, direct)");
  if (name == "direct") return solve_direct(A, b, x);
  LinearSolveOutcome out;
  MultigridOptions mo = options.multigrid;
  mo.block_size = block_size;
  auto t0 = Clock::now();
  LinearMultigrid mg(A, fixed, std::move(prolongations), mo);
  out.setup_seconds = seconds_since(t0);
  t0 = Clock::now();
  if (name == "mg") {
    LinearMultigridStep step(mg, b);
    EnergyNorm norm(A);
    LoopOptions lo;
    lo.max_iterations = options.max_iterations;
    lo.tolerance = options.tolerance;
    lo.on_iteration = options.on_iteration;
    out.result = solve_loop(step, x, norm, lo);
  } else {
    MatrixOperator op(A);
    CgOptions co;
    co.max_iterations = options.max_iterations;
    co.tolerance = options.tolerance;
    co.on_iteration = options.on_iteration;
    out.result = pcg(op, b, x, &mg, co);
  }
  out.solve_seconds = seconds_since(t0);
  return out;
}

}  // namespace cmg::solver
