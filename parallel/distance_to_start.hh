// The discretization stop's ‖x_k − x_0‖_A for the monotone solvers of a
// parallel run (DistributedTnnmg, DistributedMonotoneMultigrid;
// MonotoneStopCriterion::discretization_stop): x_0 and A x_0 are kept at
// the start, so the distance of each iterate costs no matvec,
// √((x_k − x_0)ᵀ(A x_k − A x_0)), one reduction.
#pragma once

#include <algorithm>
#include <cmath>

#include "parallel/petsc_handle.hh"

namespace cmg::parallel {

class DistanceToStart {
 public:
  /// Keeps copies of x0 and Ax0 = A x0 if `active`; otherwise stores
  /// nothing and every distance is 0. Collective.
  DistanceToStart(bool active, Vec x0, Vec Ax0) {
    if (!active) return;
    CMG_PETSC_CALL(VecDuplicate(x0, x0_.out()));
    CMG_PETSC_CALL(VecDuplicate(Ax0, Ax0_.out()));
    CMG_PETSC_CALL(VecCopy(x0, x0_));
    CMG_PETSC_CALL(VecCopy(Ax0, Ax0_));
  }
  /// ‖x − x_0‖_A, given Ax = A x; w and Aw are overwritten (work vectors of
  /// x's layout). Collective.
  double operator()(Vec x, Vec Ax, Vec w, Vec Aw) const {
    if (!x0_) return 0.0;
    CMG_PETSC_CALL(VecWAXPY(w, -1.0, x0_, x));
    CMG_PETSC_CALL(VecWAXPY(Aw, -1.0, Ax0_, Ax));
    PetscScalar e = 0;
    CMG_PETSC_CALL(VecDot(w, Aw, &e));
    return std::sqrt(std::max(0.0, static_cast<double>(e)));
  }

 private:
  Handle<Vec> x0_, Ax0_;
};

}  // namespace cmg::parallel
