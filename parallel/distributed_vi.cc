#include "parallel/distributed_vi.hh"

#include <fmt/format.h>
#include <petscdmshell.h>
#include <petscsnes.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "parallel/coarsest_solve.hh"
#include "petsc/vi_zero_tolerance.hh"

namespace cmg::parallel {
namespace {

struct Context {
  const DistributedLinearSystem* system;
  const DistributedViOptions* options;
  Handle<Vec> previous, d, Ad;
  DistributedViResult* result;
  const std::vector<double>* lower = nullptr;
  const std::vector<double>* upper = nullptr;
  std::vector<char> active;  // the previous iterate's: at a bound (free dofs)
};

/// Updates c.active from x; the number of dofs whose flag changed, over all ranks.
long active_set_changes(Context& c, Vec x, MPI_Comm comm) {
  const PetscScalar* a = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(x, &a));
  const std::vector<double>&lo = *c.lower, &hi = *c.upper;
  c.active.resize(lo.size(), 0);
  long changes = 0;
  for (std::size_t i = 0; i < lo.size(); ++i) {
    const char at_bound = lo[i] < hi[i] && (a[i] <= lo[i] || a[i] >= hi[i]);
    changes += at_bound != c.active[i];
    c.active[i] = at_bound;
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(x, &a));
  long all = 0;
  MPI_Allreduce(&changes, &all, 1, MPI_LONG, MPI_SUM, comm);
  return all;
}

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
  MPI_Comm comm;
  PetscCall(PetscObjectGetComm(reinterpret_cast<PetscObject>(x), &comm));
  const long changes = active_set_changes(*c, x, comm);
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
    if (!std::isfinite(fnorm) || !std::isfinite(correction)) *reason = SNES_DIVERGED_FNORM_NAN;
    // The reduced-space method stops only on a step that left its active
    // set as it was (petsc/petsc_vi.cc says why); the semismooth one's
    // iterates reach the bounds only in the limit.
    else if (correction <= c->options->tolerance * std::sqrt(std::max(0.0, static_cast<double>(xAx))) &&
             (c->options->method != VariationalInequalityMethod::rsls || changes == 0))
      *reason = SNES_CONVERGED_SNORM_RELATIVE;
    else if (it >= c->options->max_iterations)
      *reason = SNES_DIVERGED_MAX_IT;
  }
  PetscCall(VecCopy(x, c->previous));
  PetscFunctionReturn(0);
}

/// The DMShell hierarchy of the reduced-space method's PCMG: per level the
/// global vector's layout, P_l and |P_l|.
struct ShellHierarchy {
  MPI_Comm comm;
  std::vector<PetscInt> local_sizes;  // owned dofs per level
  std::vector<Handle<Mat>> interp, inject;
  struct Level {
    ShellHierarchy* shells;
    int level;
  };
  std::vector<Level> contexts;

  int finest() const { return static_cast<int>(local_sizes.size()) - 1; }

  static Level* context_of(DM d) {
    Level* c = nullptr;
    DMShellGetContext(d, &c);
    return c;
  }

  DM make_dm(int level) {
    DM d;
    CMG_PETSC_CALL(DMShellCreate(comm, &d));
    Handle<Vec> t;
    CMG_PETSC_CALL(VecCreateMPI(comm, local_sizes[level], PETSC_DETERMINE, t.out()));
    CMG_PETSC_CALL(DMShellSetGlobalVector(d, t));
    CMG_PETSC_CALL(DMShellSetContext(d, &contexts[level]));
    if (level > 0) CMG_PETSC_CALL(DMShellSetCoarsen(d, &coarsen));
    if (level < finest()) {
      CMG_PETSC_CALL(DMShellSetCreateInterpolation(d, &create_interpolation));
      CMG_PETSC_CALL(DMShellSetCreateInjection(d, &create_injection));
    }
    return d;
  }

  // A fresh coarser DMShell each time: the reduced-space method marks the
  // DMs it is given with their inactive sets (DMSetVI).
  static PetscErrorCode coarsen(DM fine, MPI_Comm, DM* coarse) {
    PetscFunctionBeginUser;
    Level* c = context_of(fine);
    try {
      *coarse = c->shells->make_dm(c->level - 1);
    } catch (const std::exception&) {
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "ContactMG: creating a coarse DMShell failed");
    }
    PetscFunctionReturn(0);
  }

  static PetscErrorCode create_interpolation(DM coarse, DM, Mat* p, Vec* scale) {
    PetscFunctionBeginUser;
    Level* c = context_of(coarse);
    Mat m = c->shells->interp[c->level + 1].get();
    PetscCall(PetscObjectReference(reinterpret_cast<PetscObject>(m)));
    *p = m;
    if (scale) *scale = nullptr;
    PetscFunctionReturn(0);
  }

  static PetscErrorCode create_injection(DM coarse, DM, Mat* p) {
    PetscFunctionBeginUser;
    Level* c = context_of(coarse);
    Mat m = c->shells->inject[c->level + 1].get();
    PetscCall(PetscObjectReference(reinterpret_cast<PetscObject>(m)));
    *p = m;
    PetscFunctionReturn(0);
  }
};

/// |M| entry by entry (MATMPIAIJ: both local blocks).
Handle<Mat> absolute_values(Mat M) {
  Handle<Mat> out;
  CMG_PETSC_CALL(MatDuplicate(M, MAT_COPY_VALUES, out.out()));
  Mat diag, off;
  const PetscInt* garray = nullptr;
  CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(out, &diag, &off, &garray));
  for (Mat block : {diag, off}) {
    MatInfo info;
    CMG_PETSC_CALL(MatGetInfo(block, MAT_LOCAL, &info));
    PetscScalar* v = nullptr;
    CMG_PETSC_CALL(MatSeqAIJGetArray(block, &v));
    for (PetscInt k = 0; k < static_cast<PetscInt>(info.nz_used); ++k) v[k] = std::abs(v[k]);
    CMG_PETSC_CALL(MatSeqAIJRestoreArray(block, &v));
  }
  return out;
}

void build_shells(const DistributedLinearSystem& system, const DistributedViOptions& options, MPI_Comm comm,
                  ShellHierarchy& shells) {
  const DistributedGridHierarchy& h = *options.hierarchy;
  const int level = options.level < 0 ? h.n_levels() - 1 : options.level;
  const int d = system.block_size;
  const int n = level + 1;
  shells.comm = comm;
  shells.local_sizes.resize(n);
  shells.interp.resize(n);
  shells.inject.resize(n);
  shells.contexts.resize(n);
  for (int l = 0; l < n; ++l) {
    shells.local_sizes[l] = static_cast<PetscInt>(h.level(l).n_owned_nodes) * d;
    shells.contexts[l] = {&shells, l};
  }
  for (int l = 1; l < n; ++l) {
    shells.interp[l] = solver_prolongation(h, system, n - 1, l, l == n - 1 ? &system.fixed : nullptr);
    shells.inject[l] = absolute_values(shells.interp[l]);
  }
}

/// PCMG on the prolongations of the DM hierarchy (rsls), n levels.
void use_multigrid(PC pc, const DistributedViOptions& options, int n) {
  if (n == 1) {
    use_redundant_direct_solve(pc);
    return;
  }
  CMG_PETSC_CALL(PCSetType(pc, PCMG));
  CMG_PETSC_CALL(PCMGSetLevels(pc, n, nullptr));
  CMG_PETSC_CALL(PCMGSetType(pc, PC_MG_MULTIPLICATIVE));
  CMG_PETSC_CALL(PCMGSetCycleType(pc, options.cycle_gamma == 2 ? PC_MG_CYCLE_W : PC_MG_CYCLE_V));
  CMG_PETSC_CALL(PCMGSetGalerkin(pc, PC_MG_GALERKIN_BOTH));
  CMG_PETSC_CALL(PCMGSetNumberSmooth(pc, options.smoothing));
  for (int l = 1; l < n; ++l) {
    KSP s;
    PC spc;
    CMG_PETSC_CALL(PCMGGetSmoother(pc, l, &s));
    CMG_PETSC_CALL(KSPSetType(s, KSPRICHARDSON));
    CMG_PETSC_CALL(KSPGetPC(s, &spc));
    CMG_PETSC_CALL(PCSetType(spc, PCSOR));
  }
  KSP coarse;
  PC cpc;
  CMG_PETSC_CALL(PCMGGetCoarseSolve(pc, &coarse));
  CMG_PETSC_CALL(KSPSetType(coarse, KSPPREONLY));
  CMG_PETSC_CALL(KSPGetPC(coarse, &cpc));
  use_redundant_direct_solve(cpc);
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
  Context ctx{&system, &options, {}, {}, {}, &result, &lower, &upper, {}};
  for (Vec* v : {ctx.previous.out(), ctx.d.out(), ctx.Ad.out()}) CMG_PETSC_CALL(VecDuplicate(x, v));
  result.energies.push_back(energy(system.A, system.b, x, ctx.Ad));

  Handle<Mat> J;  // the semismooth method overwrites its Jacobian
  const bool ssls = options.method == VariationalInequalityMethod::ssls;
  if (ssls) CMG_PETSC_CALL(MatDuplicate(system.A, MAT_COPY_VALUES, J.out()));
  const bool multigrid = options.hierarchy && !ssls;
  ShellHierarchy shells;  // before the SNES, which refers to them until it is destroyed
  Handle<DM> dm;
  SNES snes;
  CMG_PETSC_CALL(SNESCreate(comm, &snes));
  struct SnesGuard {
    SNES* s;
    ~SnesGuard() { SNESDestroy(s); }
  } guard{&snes};
  CMG_PETSC_CALL(SNESSetOptionsPrefix(snes, "contactmg_vi_"));
  CMG_PETSC_CALL(SNESSetType(snes, ssls ? SNESVINEWTONSSLS : SNESVINEWTONRSLS));
  if (multigrid) {  // before the function: it lives in the DM's DMSNES
    build_shells(system, options, comm, shells);
    dm = Handle<DM>(shells.make_dm(shells.finest()));
    CMG_PETSC_CALL(SNESSetDM(snes, dm));
  }
  CMG_PETSC_CALL(SNESSetFunction(snes, f, &function, &ctx));
  Mat jac = ssls ? J.get() : system.A.get();
  CMG_PETSC_CALL(SNESSetJacobian(snes, jac, jac, &jacobian, &ctx));
  CMG_PETSC_CALL(SNESVISetVariableBounds(snes, lo, hi));
  CMG_PETSC_CALL(SNESSetConvergenceTest(snes, &converged, &ctx, nullptr));
  CMG_PETSC_CALL(SNESSetTolerances(snes, 0.0, 0.0, 0.0, options.max_iterations + 1, 100000));
  // The zero tolerance scaled by the largest bound (petsc/vi_zero_tolerance.hh).
  bool own_zero_tolerance = false;
  {
    double scale = 1.0;
    for (std::size_t i = 0; i < lower.size(); ++i) {
      if (std::isfinite(lower[i])) scale = std::max(scale, std::fabs(lower[i]));
      if (std::isfinite(upper[i])) scale = std::max(scale, std::fabs(upper[i]));
    }
    MPI_Allreduce(MPI_IN_PLACE, &scale, 1, MPI_DOUBLE, MPI_MAX, comm);
    CMG_PETSC_CALL(petsc::set_vi_zero_tolerance("contactmg_vi_", options.zero_tolerance, scale, own_zero_tolerance));
  }
  KSP ksp;
  PC pc;
  CMG_PETSC_CALL(SNESGetKSP(snes, &ksp));
  CMG_PETSC_CALL(KSPSetType(ksp, ssls ? KSPGMRES : KSPCG));
  const double rtol = options.linear_tolerance > 0 ? options.linear_tolerance : std::min(1e-6, 0.1 * options.tolerance);
  CMG_PETSC_CALL(KSPSetTolerances(ksp, rtol, 0.0, PETSC_DEFAULT, 10000));
  CMG_PETSC_CALL(KSPGetPC(ksp, &pc));
  if (multigrid)
    use_multigrid(pc, options, shells.finest() + 1);
  else
    CMG_PETSC_CALL(PCSetType(pc, PCHYPRE));  // BoomerAMG: rebuilt for every reduced matrix (GAMG keeps its old sizes)
  CMG_PETSC_CALL(SNESSetFromOptions(snes));
  if (own_zero_tolerance) CMG_PETSC_CALL(petsc::clear_vi_zero_tolerance("contactmg_vi_"));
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
