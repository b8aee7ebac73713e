// The result of an iterative solve: what DUNE calls InverseOperatorResult and
// deal.II SolverControl's state. Every solver returns one; only apps/ decides
// whether non-convergence is fatal.
#pragma once

#include <string>
#include <vector>

namespace cmg::solver {

/// One row of the iteration history (one line of the solver table).
struct IterationRecord {
  int iteration = 0;
  double norm = 0.0;           ///< monitored quantity: residual norm or energy norm of the correction
  double rate = 0.0;           ///< norm / previous norm (0 for the first row)
  double energy = 0.0;         ///< J(x) where the solver knows it (monotone methods), else 0
  double error = -1.0;         ///< energy-norm error to a reference solution, -1 if unknown
  long active = -1;            ///< number of dofs at a bound (constrained solvers), -1 if n/a
  long active_changes = -1;    ///< dofs that entered or left the active set this iteration
  long inner_iterations = -1;  ///< inner linear iterations (active-set methods), -1 if n/a
};

struct SolveResult {
  int iterations = 0;
  bool converged = false;
  double rate = 0.0;  ///< asymptotic rate: geometric mean of the last reduction factors
  double initial_norm = 0.0;
  double final_norm = 0.0;
  std::string reason;  ///< why the loop stopped, in words
  std::vector<IterationRecord> history;
};

/// Geometric mean of the last `window` reduction factors of `history`,
/// ignoring rows whose norm has reached `floor` relative to the first norm
/// (round-off would otherwise spoil the rate).
double asymptotic_rate(const std::vector<IterationRecord>& history, int window = 5, double floor = 1e-13);

/// "1.234e-05": the form the stop reasons give numbers in.
std::string scientific(double v);

}  // namespace cmg::solver
