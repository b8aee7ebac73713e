// PETSc's variational-inequality Newton methods on the distributed problem:
// the competitor of DistributedTnnmg at every rank count (the parallel
// counterpart of petsc/petsc_vi.hh). The same box-constrained problem —
// min ½xᵀAx − bᵀx subject to lower ≤ x ≤ upper on the owned dofs, Dirichlet
// dofs as lower = upper — posed as the complementarity problem of
// F(x) = A x − b with constant Jacobian A:
//
//   rsls  SNESVINEWTONRSLS (reduced-space active set Newton), CG on A_II
//   ssls  SNESVINEWTONSSLS (semismooth Fischer–Burmeister Newton), GMRES
//
// both preconditioned by hypre's BoomerAMG (PCHYPRE), which needs no
// hierarchy and is rebuilt for every reduced matrix (the active-set steps
// change its size; PCGAMG refuses that). Slow on 3D elasticity, whose reduced
// matrices carry no rigid-body modes: a peer as users would run it out of the
// box, not a tuned one. Stopped on the criterion of DistributedTnnmg (the energy norm of the
// correction relative to the iterate), so that both stop at the same
// accuracy. Options prefix "contactmg_vi_" (e.g.
// PETSC_OPTIONS="-contactmg_vi_snes_vi_monitor").
#pragma once

#include <string>
#include <vector>

#include "parallel/communication.hh"
#include "parallel/distributed_system.hh"

namespace cmg::parallel {

enum class VariationalInequalityMethod { rsls, ssls };

struct DistributedViOptions {
  VariationalInequalityMethod method = VariationalInequalityMethod::rsls;
  int max_iterations = 100;
  /// Stop on ‖x_k − x_{k−1}‖_A ≤ tolerance · ‖x_k‖_A.
  double tolerance = 1e-8;
  /// The inner Krylov solve's relative tolerance; ≤ 0: min(1e-6, 0.1 · tolerance).
  double linear_tolerance = 0.0;
};

struct DistributedViResult {
  int iterations = 0;  ///< Newton steps
  bool converged = false;
  std::string reason;                ///< PETSc's converged reason, as text
  std::vector<double> corrections;   ///< ‖x_k − x_{k−1}‖_A per step
  std::vector<double> energies;      ///< J(x_k), k = 0..iterations
  long linear_iterations = 0;        ///< Krylov iterations, all steps
  double solve_seconds = 0.0;        ///< set-up of the preconditioners included
  CommunicationCount communication;  ///< this rank's, during the solve
};

/// Solves from x (projected onto the box). Collective.
DistributedViResult solve_variational_inequality(const DistributedLinearSystem& system,
                                                 const std::vector<double>& lower, const std::vector<double>& upper,
                                                 Vec x, const DistributedViOptions& options = {});

}  // namespace cmg::parallel
