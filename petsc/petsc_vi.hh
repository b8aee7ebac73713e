// PETSc's variational-inequality Newton methods as ContactMG box solvers:
// the peer most users of contact/obstacle solvers have, on exactly the
// problem ContactMG's own solvers see (solver/box_problem.hh):
//
//     min ½xᵀAx − bᵀx  subject to  lower ≤ x ≤ upper   (solver coordinates),
//
// posed to PETSc as the complementarity problem of F(x) = A x − b with the
// bounds of SNESVISetVariableBounds (±inf → PETSC_NINFINITY/PETSC_INFINITY)
// and the constant Jacobian A:
//
//   "petsc-rsls"  SNESVINEWTONRSLS (reduced space active set Newton), CG
//   "petsc-ssls"  SNESVINEWTONSSLS (semismooth Fischer–Burmeister Newton), GMRES
//
// both preconditioned by PETSc's PCMG on ContactMG's own prolongations
// (PCMGSetLevels, PCMGSetGalerkin(PC_MG_GALERKIN_BOTH), Richardson/SOR
// smoothing with the sweep counts of pdas-mg, LU on the coarsest level).
// The Dirichlet dofs (lower = upper) are eliminated before PETSc sees the
// problem, and coarse dofs whose prolongation column is then empty are
// dropped (ContactMG's "dead" coarse dofs).
//
// Every SNES has the options prefix "contactmg_", so PETSc's own monitors can
// be added from the environment, e.g.
//   PETSC_OPTIONS="-contactmg_snes_vi_monitor -contactmg_ksp_converged_reason"
//
// PETSc is initialised once per process (PetscInitialize without an MPI
// launcher runs as a singleton). This library links PETSc (and through it
// Open MPI's HDF5), so only contactmg-petsc links it, never contactmg.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "solver/box_solver.hh"

namespace cmg::petsc {

enum class ViMethod { rsls, ssls };

struct PetscViOptions {
  ViMethod method = ViMethod::rsls;
  /// Richardson/SOR sweeps before and after the coarse correction per level
  /// (each SOR application is PETSc's symmetric local sweep).
  int smoothing = 2;
  int cycle_gamma = 1;  ///< 1 = V-cycle, 2 = W-cycle
  /// The inner Krylov solve's relative tolerance; ≤ 0: min(1e-6, 0.1 · the
  /// outer tolerance), so that an inexact step does not hide the stop.
  double linear_tolerance = 0.0;
  int max_linear_iterations = 1000;
  /// SNES's absolute tolerance for "x sits on a bound" (-snes_vi_zero_tolerance),
  /// relative to max(1, the largest finite bound).
  double zero_tolerance = 1e-12;
};

/// PetscInitialize once per process (later calls do nothing); PetscFinalize at exit.
void initialize();

/// "petsc-rsls", "petsc-ssls".
const std::vector<std::string>& solver_names();

/// Registers the PETSc solvers with solver::make_box_solver (by name).
void register_solvers();

class PetscViSolver : public solver::BoxSolver {
 public:
  /// problem and its matrix are lent (must outlive the solver); the
  /// prolongations P_1..P_L (solver coordinates) are owned.
  PetscViSolver(const solver::BoxConstrainedProblem& problem, std::vector<solver::Matrix> prolongations,
                PetscViOptions options);
  PetscViSolver(solver::BoxConstrainedProblem&&, std::vector<solver::Matrix>, PetscViOptions) = delete;
  ~PetscViSolver() override;

  /// Stops on the criterion of solve_box_loop: the energy norm of the Newton
  /// correction ‖x_k − x_{k−1}‖_A ≤ tolerance · ‖x_k‖_A (relative_to_iterate),
  /// else ≤ tolerance · the first correction; max_iterations Newton steps.
  solver::BoxSolveResult solve(solver::Vector& x, const solver::BoxLoopOptions& options) override;
  std::string name() const override;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace cmg::petsc
