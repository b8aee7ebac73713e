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
// Preconditioners:
//  * given the distributed hierarchy, rsls gets PETSc's PCMG on ContactMG's
//    prolongations, as the serial petsc-rsls (petsc/petsc_vi.hh): one
//    DMShell per level whose interpolation is P_l (the finest without its
//    Dirichlet rows) and whose injection is |P_l|, so that SNESVINEWTONRSLS
//    restricts every level to the inactive dofs and the coarse dofs with an
//    inactive child (DMSetVI); Galerkin coarse matrices, Richardson/SOR
//    smoothing (PETSc's processor-local SOR), the coarsest level by
//    PCREDUNDANT + LU. The strong peer, on the same hierarchy as TNNMG.
//  * otherwise (and always for ssls, whose full-size Galerkin matrices
//    would keep the dead coarse dofs of the Dirichlet rows) hypre's
//    BoomerAMG (PCHYPRE), which needs no hierarchy and is rebuilt for every
//    reduced matrix (the active-set steps change its size; PCGAMG refuses
//    that). Slow on 3D elasticity, whose reduced matrices carry no
//    rigid-body modes (the 3D Hertz example, 66,609 dofs on 2 ranks: 223 s
//    against 0.8 s with PCMG): a peer as users would run it out of the box.
//
// Stopped on the criterion of DistributedTnnmg (the energy norm of the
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
  /// SNES's absolute tolerance for "x sits on a bound" (-snes_vi_zero_tolerance),
  /// relative to max(1, the largest finite bound over all ranks), as the
  /// serial petsc-rsls (petsc/petsc_vi.hh). PETSc's default, 1e-8 absolute,
  /// freezes dofs within 1e-8 above the obstacle near the free boundary: on
  /// the 1.44e6-dof membrane petsc-rsls ended 2.9e-8 from the solution.
  double zero_tolerance = 1e-12;
  /// rsls: PCMG on this hierarchy's levels 0..level (−1: the finest; the
  /// system lives on `level`); null: BoomerAMG.
  const DistributedGridHierarchy* hierarchy = nullptr;
  int level = -1;
  int smoothing = 2;    ///< PCMG: SOR sweeps before and after the coarse correction
  int cycle_gamma = 1;  ///< PCMG: 1 = V-cycle, 2 = W-cycle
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
