// The zero tolerance of PETSc's VI Newton methods (SNESVINEWTONRSLS /
// SSLS), shared by the serial petsc-rsls / petsc-ssls (petsc/petsc_vi.cc)
// and the parallel ones (parallel/distributed_vi.cc), so that both set it
// the same way (they did not: the serial one wrote it with std::to_string,
// whose six fixed decimals turned 1e-12 into 0, and overwrote a value the
// user had given).
//
// SNESVIGetActiveSetIS counts a dof as active when x ≤ l + tol (or
// x ≥ u − tol) and the function points outwards; PETSc's default tol is
// 1e-8, absolute — near a free boundary, where the solution approaches the
// obstacle quadratically, that freezes dofs which are still free (measured:
// the level-8 membrane 2.9e-8 off TNNMG's solution, 1.5e-13 with the scaled
// tolerance). PETSc 3.18 has no setter: the value goes through the options
// database under the solver's prefix, right before SNESSetFromOptions reads
// it, and is cleared after, so that the next solve sets its own scale.
#pragma once

#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

namespace cmg::petsc {

/// `relative` × max(1, the largest finite |bound|) (the caller reduces
/// bound_scale over ranks) as -<prefix>snes_vi_zero_tolerance, unless the
/// user's options already hold one (that wins). Returns whether it was set
/// here (then clear_vi_zero_tolerance after SNESSetFromOptions).
inline PetscErrorCode set_vi_zero_tolerance(const std::string& prefix, double relative, double bound_scale,
                                            bool& set_here) {
  const std::string key = "-" + prefix + "snes_vi_zero_tolerance";
  PetscBool given = PETSC_FALSE;
  PetscCall(PetscOptionsHasName(nullptr, nullptr, key.c_str(), &given));
  set_here = !given;
  if (!set_here) return 0;
  char value[32];
  std::snprintf(value, sizeof value, "%.17g", relative * std::max(1.0, bound_scale));
  PetscCall(PetscOptionsSetValue(nullptr, key.c_str(), value));
  return 0;
}

inline PetscErrorCode clear_vi_zero_tolerance(const std::string& prefix) {
  PetscCall(PetscOptionsClearValue(nullptr, ("-" + prefix + "snes_vi_zero_tolerance").c_str()));
  return 0;
}

}  // namespace cmg::petsc
