// The solver loop for box-constrained problems: the one LoopSolver
// (loop_solver.hh) iterating a monotone method (projected GS, TNNMG,
// monotone multigrid, ...) with the energy norm that keeps A x (one product
// per iteration for the correction, the energy and the error) and the
// monitors of loop_monitors.hh: per iteration the energy J, the energy norm
// of the correction, its rate, the active set and its changes, and
// optionally the energy-norm error to a reference solution (DESIGN.md
// "Rates honestly"), plus any monitors of the caller.
#pragma once

#include <vector>

#include "solver/box_problem.hh"
#include "solver/loop_monitors.hh"
#include "solver/loop_solver.hh"

namespace cmg::solver {

struct BoxLoopOptions {
  LoopOptions loop;  ///< iterations, tolerance (on the correction norm), printing
  /// Optional reference solution (lent): adds ‖x_k − x*‖_A to the history and
  /// bases the reported rate on it instead of on the corrections.
  const Vector* reference = nullptr;
  /// Relative size of an energy increase that counts as a monotonicity
  /// violation (relative to |J| + |J_0 − J|; the round-off of evaluating J,
  /// 64 ε (½Σ|x_i(Ax)_i| + Σ|b_i x_i|), is allowed on top).
  double energy_increase_tolerance = 1e-12;
};

struct BoxSolveResult : SolveResult {
  long energy_increases = 0;  ///< iterations whose energy rose beyond round-off
  double error_rate = 0.0;    ///< asymptotic rate of the error (with a reference), else 0
};

/// Projects x onto the box, then iterates. History row k: energy J(x_k), norm =
/// ‖x_k − x_{k−1}‖_A, rate = norm ratio, active = number of non-fixed dofs at a
/// bound, active_changes = dofs that entered or left that set, error (with a
/// reference). Stops on correction norm ≤ tolerance · first correction norm,
/// max_iterations, or a NaN/inf (not converged; the reason names the first
/// non-finite dof and its node).
BoxSolveResult solve_box_loop(IterationStep& step, const BoxConstrainedProblem& problem, Vector& x,
                              const BoxLoopOptions& options);

/// The same with the caller's monitors (lent), called after the built-in
/// ones, so that they see the energy, active-set and error columns filled.
BoxSolveResult solve_box_loop(IterationStep& step, const BoxConstrainedProblem& problem, Vector& x,
                              const BoxLoopOptions& options, const std::vector<LoopMonitor*>& monitors);

}  // namespace cmg::solver
