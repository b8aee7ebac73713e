// The linear solvers of ContactMG by name, for problems without constraints
// (and as the reference of "what does contact cost"):
//
//   "mg"     linear multigrid cycles (Galerkin coarse matrices, block
//            Gauss-Seidel smoothing, CHOLMOD on the coarsest level), stopped
//            on the energy norm of the correction (solve_loop);
//   "mg-cg"  CG preconditioned by one cycle, stopped on the relative residual;
//   "direct" one CHOLMOD factorisation and solve.
//
// A registry like that of the box-constrained solvers (box_solver.hh), so
// that a comparison study of linear solvers is a loop over names.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "solver/linear_multigrid.hh"
#include "solver/solve_result.hh"
#include "solver/types.hh"

namespace cmg::solver {

struct LinearSolveOptions {
  int max_iterations = 100;
  double tolerance = 1e-8;
  MultigridOptions multigrid;  ///< the cycle of mg and mg-cg (block size: the call's)
  std::function<void(const IterationRecord&)> on_iteration;
};

struct LinearSolveOutcome {
  SolveResult result;
  double setup_seconds = 0.0;  ///< hierarchy or factorisation
  double solve_seconds = 0.0;
};

const std::vector<std::string>& linear_solver_names();
bool is_linear_solver(const std::string& name);

/// Solves A x = b from x (fixed dofs: A has identity rows there and x holds
/// their values) with the solver `name` on the hierarchy P_1..P_L (dofs,
/// blocks of `block_size` expanded). Throws std::invalid_argument for an
/// unknown name and std::runtime_error if the factorisation fails (the
/// message says why: typically a matrix that is not positive definite).
LinearSolveOutcome solve_linear(const std::string& name, const Matrix& A, const Vector& b, const DofMask& fixed,
                                std::vector<Matrix> prolongations, int block_size, Vector& x,
                                const LinearSolveOptions& options);

}  // namespace cmg::solver
