// The coarsest solve of the parallel multigrid methods: the coarsest matrix
// gathered onto every rank (PCREDUNDANT) and factorised there by MUMPS.
//
// Why MUMPS and not the LU PCREDUNDANT picks by itself: on one rank PETSc
// hands the (one-process MATMPIAIJ) matrix to MUMPS anyway, on more ranks the
// gathered MATSEQAIJ went to PETSc's own sparse LU, which was 12–17 × slower
// per factorisation (3D mortar Hertz, 2,829 coarsest dofs, nested dissection,
// fill 10.5: 0.39 s against 0.023–0.035 s), so TNNMG's refactorisations after
// truncation changes made the 2-rank solve slower than the 1-rank one.
// CHOLMOD (what the serial DirectSolver uses) measured the same as MUMPS
// there but takes no MATMPIAIJ, so one rank could not use it.
#pragma once

#include <petscksp.h>

#include "parallel/petsc_handle.hh"

namespace cmg::parallel {

/// Makes `pc` the redundant direct coarsest solve (options prefix of `pc`
/// plus "redundant_" still overrides it, e.g. ..._redundant_pc_factor_mat_solver_type).
inline void use_redundant_direct_solve(PC pc) {
  CMG_PETSC_CALL(PCSetType(pc, PCREDUNDANT));
  KSP inner;
  PC ipc;
  CMG_PETSC_CALL(PCRedundantGetKSP(pc, &inner));
  CMG_PETSC_CALL(KSPGetPC(inner, &ipc));
  CMG_PETSC_CALL(PCSetType(ipc, PCLU));
  CMG_PETSC_CALL(PCFactorSetMatSolverType(ipc, MATSOLVERMUMPS));
}

}  // namespace cmg::parallel
