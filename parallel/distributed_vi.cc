#include "parallel/distributed_vi.hh"

#include <petscsnes.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace cmg::parallel {
namespace {

struct Context {
  const DistributedLinearSystem* system;
  const DistributedViOptions* options;
  Handle<Vec> previous, d, Ad;
  DistributedViResult* result;
};

double energy(Mat A, Vec b, Vec x, Vec work) {
  CMG_PETSC_CALL(MatMult(A, x, work));
  PetscScalar xAx = 0, bx = 0;
  CMG_PETSC_CALL(VecDot(x, work, &xAx));
  CMG_PETSC_CALL(VecDot(b, x, &bx));
  return 0.5 * xAx - bx;
}

PetscErrorCode function(SNES, Vec x, Vec f, void* ctx) {
  PetscFunctionBeginUser;
  const auto* c = static_cast<Context*>(ctx);
  PetscCall(MatMult(c->system->A, x, f));  // F(x) = A x − b
  PetscCall(VecAXPY(f, -1.0, c->system->b));
  PetscFunctionReturn(0);
}

PetscErrorCode jacobian(SNES, Vec, Mat J, Mat, void* ctx) {
  PetscFunctionBeginUser;
  // The semismooth method scales and shifts the matrix it is given in place
  // (D_a + D_b A): A afresh every step. The reduced-space one only takes
  // submatrices of it.
  const auto* c = static_cast<Context*>(ctx);
  if (c->options->method == VariationalInequalityMethod::ssls)
    PetscCall(MatCopy(c->system->A, J, SAME_NONZERO_PATTERN));
  PetscFunctionReturn(0);
}

PetscErrorCode converged(SNES snes, PetscInt it, PetscReal, PetscReal, PetscReal fnorm, SNESConvergedReason* reason,
                         void* ctx) {
  PetscFunctionBeginUser;
  auto* c = static_cast<Context*>(ctx);
  Vec x;
  PetscCall(SNESGetSolution(snes, &x));
  *reason = SNES_CONVERGED_ITERATING;
  if (it > 0) {
    PetscCall(VecWAXPY(c->d, -1.0, c->previous, x));
    PetscCall(MatMult(c->system->A, c->d, c->Ad));
    PetscScalar dAd = 0, xAx = 0;
    PetscCall(VecDot(c->d, c->Ad, &dAd));
    PetscCall(MatMult(c->system->A, x, c->Ad));
    PetscCall(VecDot(x, c->Ad, &xAx));
    PetscScalar bx = 0;
    PetscCall(VecDot(c->system->b, x, &bx));
    const double correction = std::sqrt(std::max(0.0, static_cast<double>(dAd)));
    c->result->corrections.push_back(correction);
    c->result->energies.push_back(0.5 * xAx - bx);
    c->result->iterations = static_cast<int>(it);
    if (!std::isfinite(fnorm) || !std::isfinite(correction))
      *reason = SNES_DIVERGED_FNORM_NAN;
    else if (correction <= c->options->tolerance * std::sqrt(std::max(0.0, static_cast<double>(xAx))))
      *reason = SNES_CONVERGED_SNORM_RELATIVE;
    else if (it >= c->options->max_iterations)
      *reason = SNES_DIVERGED_MAX_IT;
  }
  PetscCall(VecCopy(x, c->previous));
  PetscFunctionReturn(0);
}

}  // namespace

DistributedViResult solve_variational_inequality(const DistributedLinearSystem& system,
                                                 const std::vector<double>& lower, const std::vector<double>& upper,
                                                 Vec x, const DistributedViOptions& options) {
  DistributedViResult result;
  const double t0 = MPI_Wtime();
  const CommunicationCount c0 = CommunicationCount::now();
  MPI_Comm comm;
  CMG_PETSC_CALL(PetscObjectGetComm(reinterpret_cast<PetscObject>(system.A.get()), &comm));
  PetscInt n = 0, first = 0, end = 0;
  CMG_PETSC_CALL(VecGetLocalSize(x, &n));
  CMG_PETSC_CALL(VecGetOwnershipRange(x, &first, &end));
  if (static_cast<std::size_t>(n) != lower.size() || lower.size() != upper.size())
    throw std::invalid_argument("solve_variational_inequality: bounds are not one per owned dof");
  Handle<Vec> lo, hi, f;
  for (Vec* v : {lo.out(), hi.out(), f.out()}) CMG_PETSC_CALL(VecDuplicate(x, v));
  {
    PetscScalar *l = nullptr, *h = nullptr, *xa = nullptr;
    CMG_PETSC_CALL(VecGetArray(lo, &l));
    CMG_PETSC_CALL(VecGetArray(hi, &h));
    CMG_PETSC_CALL(VecGetArray(x, &xa));
    for (PetscInt i = 0; i < n; ++i) {
      l[i] = std::isfinite(lower[i]) ? lower[i] : PETSC_NINFINITY;
      h[i] = std::isfinite(upper[i]) ? upper[i] : PETSC_INFINITY;
      xa[i] = std::clamp(xa[i], lower[i], upper[i]);
    }
    CMG_PETSC_CALL(VecRestoreArray(x, &xa));
    CMG_PETSC_CALL(VecRestoreArray(hi, &h));
    CMG_PETSC_CALL(VecRestoreArray(lo, &l));
  }
  Context ctx{&system, &options, {}, {}, {}, &result};
  for (Vec* v : {ctx.previous.out(), ctx.d.out(), ctx.Ad.out()}) CMG_PETSC_CALL(VecDuplicate(x, v));
  result.energies.push_back(energy(system.A, system.b, x, ctx.Ad));

  Handle<Mat> J;  // the semismooth method overwrites its Jacobian
  const bool ssls = options.method == VariationalInequalityMethod::ssls;
  if (ssls) CMG_PETSC_CALL(MatDuplicate(system.A, MAT_COPY_VALUES, J.out()));
  SNES snes;
  CMG_PETSC_CALL(SNESCreate(comm, &snes));
  struct SnesGuard {
    SNES* s;
    ~SnesGuard() { SNESDestroy(s); }
  } guard{&snes};
  CMG_PETSC_CALL(SNESSetOptionsPrefix(snes, "contactmg_vi_"));
  CMG_PETSC_CALL(SNESSetType(snes, ssls ? SNESVINEWTONSSLS : SNESVINEWTONRSLS));
  CMG_PETSC_CALL(SNESSetFunction(snes, f, &function, &ctx));
  Mat jac = ssls ? J.get() : system.A.get();
  CMG_PETSC_CALL(SNESSetJacobian(snes, jac, jac, &jacobian, &ctx));
  CMG_PETSC_CALL(SNESVISetVariableBounds(snes, lo, hi));
  CMG_PETSC_CALL(SNESSetConvergenceTest(snes, &converged, &ctx, nullptr));
  CMG_PETSC_CALL(SNESSetTolerances(snes, 0.0, 0.0, 0.0, options.max_iterations + 1, 100000));
  KSP ksp;
  PC pc;
  CMG_PETSC_CALL(SNESGetKSP(snes, &ksp));
  CMG_PETSC_CALL(KSPSetType(ksp, ssls ? KSPGMRES : KSPCG));
  const double rtol = options.linear_tolerance > 0 ? options.linear_tolerance : std::min(1e-6, 0.1 * options.tolerance);
  CMG_PETSC_CALL(KSPSetTolerances(ksp, rtol, 0.0, PETSC_DEFAULT, 10000));
  CMG_PETSC_CALL(KSPGetPC(ksp, &pc));
  CMG_PETSC_CALL(PCSetType(pc, PCHYPRE));  // BoomerAMG: rebuilt for every reduced matrix (GAMG keeps its old sizes)
  CMG_PETSC_CALL(SNESSetFromOptions(snes));
  CMG_PETSC_CALL(SNESSolve(snes, nullptr, x));
  SNESConvergedReason reason;
  CMG_PETSC_CALL(SNESGetConvergedReason(snes, &reason));
  PetscInt linear = 0;
  CMG_PETSC_CALL(SNESGetLinearSolveIterations(snes, &linear));
  result.linear_iterations = linear;
  result.converged = reason > 0;
  result.reason = SNESConvergedReasons[reason];
  result.solve_seconds = MPI_Wtime() - t0;
  result.communication = CommunicationCount::now() - c0;
  return result;
}

}  // namespace cmg::parallel
