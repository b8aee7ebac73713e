// Preconditioned conjugate gradients (Hestenes & Stiefel), typically with one
// multigrid V-cycle as preconditioner: the robust outer Krylov method for the
// linear systems of ContactMG and the inner solver of active-set methods.
#pragma once

#include <functional>

#include "solver/operator.hh"
#include "solver/solve_result.hh"

namespace cmg::solver {

struct CgOptions {
  int max_iterations = 500;
  double tolerance = 1e-8;  ///< on the relative residual ‖r_k‖ / ‖r_0‖ (Euclidean)
  std::function<void(const IterationRecord&)> on_iteration;
};

/// Solves A x = b from the given x. A must be symmetric positive definite and
/// M (may be null: no preconditioner) symmetric positive definite as well.
/// History: row 0 is the start (norm 1), row k the relative residual after k
/// iterations. Stops on tolerance, max_iterations, a NaN/inf residual, or a
/// breakdown (pᵀAp ≤ 0: A not positive definite; rᵀz ≤ 0: M not positive
/// definite); the reason says which.
SolveResult pcg(const LinearOperator& A, const Vector& b, Vector& x, Preconditioner* M, const CgOptions& options);

}  // namespace cmg::solver
