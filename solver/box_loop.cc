#include "solver/box_loop.hh"

#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace cmg::solver {

namespace {

// The reason of a NaN or infinity: the first dof of the iterate that is not
// finite (and its node), else the energy, so that bad data can be traced.
std::string breakdown_reason(const IterationRecord& rec, const Vector& x, int block_size) {
  long dof = -1;
  for (long i = 0; i < x.size() && dof < 0; ++i)
    if (!std::isfinite(x[i])) dof = i;
  return "NaN or infinity in the iterate at iteration " + std::to_string(rec.iteration) +
         (dof >= 0 ? ", first at dof " + std::to_string(dof) + " (node " + std::to_string(dof / block_size) + ")"
                   : std::string(" (in the energy)"));
}

}  // namespace

BoxSolveResult solve_box_loop(IterationStep& step, const BoxConstrainedProblem& problem, Vector& x,
                              const BoxLoopOptions& options) {
  return solve_box_loop(step, problem, x, options, {});
}

BoxSolveResult solve_box_loop(IterationStep& step, const BoxConstrainedProblem& problem, Vector& x,
                              const BoxLoopOptions& options, const std::vector<LoopMonitor*>& monitors) {
  if (x.size() != problem.size())
    throw std::invalid_argument("solve_box_loop: x has " + std::to_string(x.size()) + " entries, the problem " +
                                std::to_string(problem.size()));
  const Matrix& A = problem.matrix();
  problem.project(x);
  IncrementalEnergyNorm norm(A);
  LoopSolver loop(step, norm, options.loop);
  EnergyMonitor energy(A, problem.rhs(), options.energy_increase_tolerance);
  ActiveSetMonitor active(problem);
  loop.add_monitor(energy);
  loop.add_monitor(active);
  std::unique_ptr<ReferenceErrorMonitor> error;
  if (options.reference) {
    error = std::make_unique<ReferenceErrorMonitor>(A, *options.reference);
    loop.add_monitor(*error);
  }
  for (LoopMonitor* m : monitors) loop.add_monitor(*m);
  const int block_size = problem.block_size();
  loop.set_breakdown_reason(
      [block_size](const IterationRecord& rec, const Vector& xk) { return breakdown_reason(rec, xk, block_size); });

  BoxSolveResult result;
  static_cast<SolveResult&>(result) = loop.solve(x);
  result.energy_increases = energy.increases();
  // After a NaN the rate stays the correction rate: the error column is garbage.
  if (options.reference && !loop.broke_down()) {
    result.error_rate = error_rate(result.history);
    result.rate = result.error_rate;
  }
  return result;
}

}  // namespace cmg::solver
