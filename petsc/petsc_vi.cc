#include "petsc/petsc_vi.hh"

#include <petscdmshell.h>
#include <petscsnes.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <mutex>
#include <stdexcept>
#include <string>

#include "petsc/vi_zero_tolerance.hh"
#include "solver/timer.hh"

namespace cmg::petsc {
namespace {

using solver::Matrix;
using solver::Vector;

/// A PETSc call in C++ code: its error becomes a std::runtime_error.
void check(PetscErrorCode ierr, const char* what) {
  if (ierr == 0) return;
  const char* text = nullptr;
  PetscErrorMessage(ierr, &text, nullptr);
  throw std::runtime_error(std::string("PETSc: ") + what + " failed: " + (text ? text : "unknown error"));
}
#define CMG_PETSC(call) check((call), #call)

/// A SeqAIJ copy of an Eigen CSR matrix.
Mat to_petsc(const Matrix& m) {
  std::vector<PetscInt> ia(m.rows() + 1), ja(m.nonZeros());
  std::vector<PetscScalar> va(m.nonZeros());
  ia[0] = 0;
  PetscInt k = 0;
  for (int r = 0; r < m.outerSize(); ++r) {
    for (Matrix::InnerIterator it(m, r); it; ++it, ++k) {
      ja[k] = it.col();
      va[k] = it.value();
    }
    ia[r + 1] = k;
  }
  Mat out;
  CMG_PETSC(MatCreate(PETSC_COMM_SELF, &out));
  CMG_PETSC(MatSetSizes(out, m.rows(), m.cols(), m.rows(), m.cols()));
  CMG_PETSC(MatSetType(out, MATSEQAIJ));
  CMG_PETSC(MatSeqAIJSetPreallocationCSR(out, ia.data(), ja.data(), va.data()));
  return out;
}

/// Rows `rows` and columns `cols` (ascending index lists) of m.
Matrix submatrix(const Matrix& m, const std::vector<int>& rows, const std::vector<int>& cols) {
  std::vector<int> col_of(m.cols(), -1);
  for (std::size_t j = 0; j < cols.size(); ++j) col_of[cols[j]] = static_cast<int>(j);
  std::vector<Eigen::Triplet<double>> t;
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (Matrix::InnerIterator it(m, rows[i]); it; ++it)
      if (col_of[it.col()] >= 0 && it.value() != 0.0) t.emplace_back(static_cast<int>(i), col_of[it.col()], it.value());
  Matrix s(static_cast<int>(rows.size()), static_cast<int>(cols.size()));
  s.setFromTriplets(t.begin(), t.end());
  s.makeCompressed();
  return s;
}

std::once_flag init_flag;

}  // namespace

void initialize() {
  std::call_once(init_flag, [] {
    PetscBool done = PETSC_FALSE;
    PetscInitialized(&done);
    if (done) return;
    // PETSc's signal handler would turn a crash (or an external kill) into
    // its own error print; the CLI keeps the default behaviour.
    static char prog[] = "contactmg-petsc", nosig[] = "-no_signal_handler";
    static char* args[] = {prog, nosig, nullptr};
    int argc = 2;
    char** argv = args;
    CMG_PETSC(PetscInitialize(&argc, &argv, nullptr, nullptr));
    // PETSc registers its classes on first use: a cost of the process, not
    // of the first level's set-up.
    CMG_PETSC(SNESInitializePackage());
    std::atexit([] { PetscFinalize(); });
  });
}

const std::vector<std::string>& solver_names() {
  static const std::vector<std::string> names{"petsc-rsls", "petsc-ssls"};
  return names;
}

void register_solvers() {
  for (const auto& name : solver_names())
    solver::register_box_solver(name, [name](const solver::BoxConstrainedProblem& problem,
                                             std::vector<Matrix> prolongations,
                                             const solver::BoxSolverOptions& options) {
      PetscViOptions po;
      po.method = name == "petsc-ssls" ? ViMethod::ssls : ViMethod::rsls;
      // The inner multigrid of pdas-mg (the same keys of the parameter file).
      po.smoothing = std::max(1, std::max(options.pdas.linear.pre_smoothing, options.pdas.linear.post_smoothing));
      po.cycle_gamma = options.pdas.linear.cycle_gamma;
      return std::unique_ptr<solver::BoxSolver>(std::make_unique<PetscViSolver>(problem, std::move(prolongations), po));
    });
}

/// One DMShell per level; the context says which level.
struct LevelContext {
  PetscViSolver::Impl* impl;
  int level;
};

struct PetscViSolver::Impl {
  const solver::BoxConstrainedProblem& problem;
  PetscViOptions options;
  std::vector<int> free;    // solver dofs PETSc sees (the non-fixed ones), ascending
  std::vector<Mat> interp;  // interp[l]: level l−1 → l (PETSc levels 0..L), [0] unused
  std::vector<Mat> inject;  // |interp[l]|: marks the coarse dofs with a free child (DMCoarsen_SNESVI)
  std::vector<PetscInt> sizes;
  std::vector<LevelContext> contexts;
  Mat A = nullptr, J = nullptr;
  Vec b = nullptr, x = nullptr, f = nullptr, lo = nullptr, hi = nullptr;
  DM dm = nullptr;
  SNES snes = nullptr;
  std::string prefix;

  // State of one solve (read by the convergence test).
  const solver::BoxLoopOptions* loop = nullptr;
  Vector full, previous;  // iterates in solver coordinates (fixed dofs included)
  solver::DofMask active, previous_active;
  solver::BoxSolveResult result;
  double first_norm = 0.0;
  PetscInt linear_before = 0;

  Impl(const solver::BoxConstrainedProblem& p, PetscViOptions o) : problem(p), options(o) {}

  ~Impl() {
    SNESDestroy(&snes);
    DMDestroy(&dm);
    for (Mat& m : interp) MatDestroy(&m);
    for (Mat& m : inject) MatDestroy(&m);
    MatDestroy(&A);
    MatDestroy(&J);
    for (Vec* v : {&b, &x, &f, &lo, &hi}) VecDestroy(v);
  }

  int finest() const { return static_cast<int>(sizes.size()) - 1; }

  DM make_dm(int level) {
    DM d;
    CMG_PETSC(DMShellCreate(PETSC_COMM_SELF, &d));
    Vec t;
    CMG_PETSC(VecCreateSeq(PETSC_COMM_SELF, sizes[level], &t));
    CMG_PETSC(DMShellSetGlobalVector(d, t));
    CMG_PETSC(VecDestroy(&t));
    CMG_PETSC(DMShellSetContext(d, &contexts[level]));
    if (level > 0) {
      CMG_PETSC(DMShellSetCoarsen(d, &coarsen));
    }
    if (level < finest()) {
      CMG_PETSC(DMShellSetCreateInterpolation(d, &create_interpolation));
      CMG_PETSC(DMShellSetCreateInjection(d, &create_injection));
    }
    return d;
  }

  static LevelContext* context_of(DM d) {
    LevelContext* c = nullptr;
    DMShellGetContext(d, &c);
    return c;
  }

  // A fresh coarser DMShell each time: the reduced-space method marks the
  // DMs it is given with their inactive sets (DMSetVI), so they must not be
  // shared between set-ups.
  static PetscErrorCode coarsen(DM fine, MPI_Comm, DM* coarse) {
    PetscFunctionBeginUser;
    LevelContext* c = context_of(fine);
    try {
      *coarse = c->impl->make_dm(c->level - 1);
    } catch (const std::exception&) {
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "ContactMG: creating a coarse DMShell failed");
    }
    PetscFunctionReturn(0);
  }

  static PetscErrorCode create_interpolation(DM coarse, DM, Mat* p, Vec* scale) {
    PetscFunctionBeginUser;
    LevelContext* c = context_of(coarse);
    Mat m = c->impl->interp[c->level + 1];
    PetscCall(PetscObjectReference(reinterpret_cast<PetscObject>(m)));
    *p = m;
    if (scale) *scale = nullptr;
    PetscFunctionReturn(0);
  }

  static PetscErrorCode create_injection(DM coarse, DM, Mat* p) {
    PetscFunctionBeginUser;
    LevelContext* c = context_of(coarse);
    Mat m = c->impl->inject[c->level + 1];
    PetscCall(PetscObjectReference(reinterpret_cast<PetscObject>(m)));
    *p = m;
    PetscFunctionReturn(0);
  }

  static PetscErrorCode function(SNES, Vec xv, Vec fv, void* ctx) {
    PetscFunctionBeginUser;
    auto* self = static_cast<Impl*>(ctx);
    PetscCall(MatMult(self->A, xv, fv));  // F(x) = A x − b
    PetscCall(VecAXPY(fv, -1.0, self->b));
    PetscFunctionReturn(0);
  }

  static PetscErrorCode jacobian(SNES, Vec, Mat jac, Mat, void* ctx) {
    PetscFunctionBeginUser;
    auto* self = static_cast<Impl*>(ctx);
    // The Jacobian is A. The semismooth method scales and shifts the matrix
    // it is given in place (D_a + D_b A), so it gets A afresh each step; the
    // reduced-space method only takes submatrices and keeps it.
    if (self->options.method == ViMethod::ssls) PetscCall(MatCopy(self->A, jac, SAME_NONZERO_PATTERN));
    PetscFunctionReturn(0);
  }

  static PetscErrorCode converged(SNES s, PetscInt it, PetscReal, PetscReal, PetscReal fnorm,
                                  SNESConvergedReason* reason, void* ctx) {
    PetscFunctionBeginUser;
    auto* self = static_cast<Impl*>(ctx);
    try {
      *reason = self->test(s, static_cast<int>(it), fnorm);
    } catch (const std::exception&) {
      SETERRQ(PETSC_COMM_SELF, PETSC_ERR_LIB, "ContactMG: the convergence test failed");
    }
    PetscFunctionReturn(0);
  }

  /// The iterate of PETSc (free dofs) into `full`.
  void gather(Vec xv) {
    const PetscScalar* a;
    CMG_PETSC(VecGetArrayRead(xv, &a));
    for (std::size_t i = 0; i < free.size(); ++i) full[free[i]] = a[i];
    CMG_PETSC(VecRestoreArrayRead(xv, &a));
  }

  /// The stop criterion of the report (solver::LoopOptions: the energy norm
  /// of the correction relative to the iterate, or to the first correction),
  /// and one history row per Newton step, as -snes_vi_monitor would print
  /// it plus the columns of ContactMG's tables.
  SNESConvergedReason test(SNES s, int it, double fnorm) {
    Vec xv;
    CMG_PETSC(SNESGetSolution(s, &xv));
    gather(xv);
    const Matrix& Am = problem.matrix();
    const solver::LoopOptions& lo = loop->loop;
    if (it == 0) {
      previous = full;
      problem.active_set(full, previous_active);
      CMG_PETSC(SNESGetLinearSolveIterations(s, &linear_before));
      return SNES_CONVERGED_ITERATING;
    }
    if (!full.allFinite() || !std::isfinite(fnorm)) {
      result.reason = "the iterate has non-finite values (NaN or inf) at Newton step " + std::to_string(it);
      return SNES_DIVERGED_FNORM_NAN;
    }
    const Vector d = full - previous;
    const Vector Ax = Am * full;
    solver::IterationRecord rec;
    rec.iteration = it;
    rec.norm = std::sqrt(std::max(d.dot(Am * d), 0.0));
    rec.rate =
        result.history.empty() || result.history.back().norm == 0.0 ? 0.0 : rec.norm / result.history.back().norm;
    rec.energy = 0.5 * full.dot(Ax) - problem.rhs().dot(full);
    problem.active_set(full, active);
    long n_active = 0, changes = 0;
    for (std::size_t i = 0; i < active.size(); ++i) {
      n_active += active[i] ? 1 : 0;
      changes += active[i] != previous_active[i] ? 1 : 0;
    }
    rec.active = n_active;
    rec.active_changes = changes;
    PetscInt linear = 0;
    CMG_PETSC(SNESGetLinearSolveIterations(s, &linear));
    rec.inner_iterations = linear - linear_before;
    linear_before = linear;
    if (loop->reference) {
      const Vector e = full - *loop->reference;
      rec.error = std::sqrt(std::max(e.dot(Am * e), 0.0));
    }
    if (result.history.empty()) first_norm = rec.norm;
    result.history.push_back(rec);
    if (lo.on_iteration) lo.on_iteration(rec);
    previous = full;
    previous_active.swap(active);
    const double scale = lo.relative_to_iterate ? std::sqrt(std::max(full.dot(Ax), 0.0)) : first_norm;
    if (fnorm == 0.0) {  // the next Newton direction would be zero (SNES: a failed line search)
      result.reason = "F(x) = 0 on the inactive set";
      return SNES_CONVERGED_FNORM_ABS;
    }
    if (rec.norm == 0.0) {
      result.reason = "the Newton correction is zero";
      return SNES_CONVERGED_SNORM_RELATIVE;
    }
    // The reduced-space method is an active-set method: a small step while
    // its active set still moves is no sign of convergence (the active set
    // grows a ring a step from a zero start; on the 1.44e6-dof membrane the
    // step test alone stopped 2.9e-8 from the solution in the energy norm).
    // So it stops only on a step that left the active set as it was, the
    // criterion of primal-dual active-set methods (Hintermüller, Ito &
    // Kunisch 2003). The semismooth method's iterates reach the bounds only
    // in the limit: the step test alone.
    const bool settled = options.method != ViMethod::rsls || changes == 0;
    if (rec.norm <= lo.tolerance * scale && settled) {
      result.reason = "‖x_k − x_{k−1}‖_A = " + solver::scientific(rec.norm) + " ≤ " + solver::scientific(lo.tolerance) +
                      (lo.relative_to_iterate ? " · ‖x_k‖_A" : " · first correction");
      return SNES_CONVERGED_SNORM_RELATIVE;
    }
    return SNES_CONVERGED_ITERATING;
  }

  void build(const std::vector<Matrix>& prolongations) {
    const int n = problem.size();
    const solver::DofMask& fixed = problem.fixed();
    for (int i = 0; i < n; ++i)
      if (!fixed[i]) free.push_back(i);
    const Matrix& Am = problem.matrix();
    A = to_petsc(submatrix(Am, free, free));
    CMG_PETSC(MatDuplicate(A, MAT_COPY_VALUES, &J));

    // The hierarchy on the free dofs: rows of P_L at the free dofs, then
    // (level by level downwards) the coarse dofs with a non-empty column
    // kept and the rows of the next prolongation restricted to them.
    const int L = static_cast<int>(prolongations.size());
    std::vector<Matrix> ps(L + 1);
    std::vector<int> rows = free;
    std::vector<std::vector<int>> kept(L + 1);
    kept[L] = free;
    int coarsest = L;
    for (int l = L; l >= 1; --l) {
      const Matrix& P = prolongations[l - 1];
      if (P.rows() != (l == L ? n : static_cast<long>(prolongations[l].cols())))
        throw std::invalid_argument("PetscViSolver: the prolongations do not fit the problem");
      std::vector<char> used(P.cols(), 0);
      for (int r : rows)
        for (Matrix::InnerIterator it(P, r); it; ++it)
          if (it.value() != 0.0) used[it.col()] = 1;
      std::vector<int> cols;
      for (int c = 0; c < P.cols(); ++c)
        if (used[c]) cols.push_back(c);
      if (cols.empty()) break;
      ps[l] = submatrix(P, rows, cols);
      kept[l - 1] = cols;
      rows = cols;
      coarsest = l - 1;
    }
    // PETSc levels 0..L − coarsest.
    const int levels = L - coarsest + 1;
    sizes.resize(levels);
    interp.assign(levels, nullptr);
    inject.assign(levels, nullptr);
    for (int k = 0; k < levels; ++k) sizes[k] = static_cast<PetscInt>(kept[coarsest + k].size());
    for (int k = 1; k < levels; ++k) {
      const Matrix& P = ps[coarsest + k];
      interp[k] = to_petsc(P);
      inject[k] = to_petsc(P.cwiseAbs());
    }
    contexts.resize(levels);
    for (int k = 0; k < levels; ++k) contexts[k] = LevelContext{this, k};

    const PetscInt nf = static_cast<PetscInt>(free.size());
    for (Vec* v : {&b, &x, &f, &lo, &hi}) CMG_PETSC(VecCreateSeq(PETSC_COMM_SELF, nf, v));
    double bound_scale = 1.0;
    PetscScalar *l_a, *h_a;
    CMG_PETSC(VecGetArray(lo, &l_a));
    CMG_PETSC(VecGetArray(hi, &h_a));
    for (PetscInt i = 0; i < nf; ++i) {
      const double l = problem.lower()[free[i]], h = problem.upper()[free[i]];
      l_a[i] = std::isfinite(l) ? l : PETSC_NINFINITY;
      h_a[i] = std::isfinite(h) ? h : PETSC_INFINITY;
      if (std::isfinite(l)) bound_scale = std::max(bound_scale, std::fabs(l));
      if (std::isfinite(h)) bound_scale = std::max(bound_scale, std::fabs(h));
    }
    CMG_PETSC(VecRestoreArray(lo, &l_a));
    CMG_PETSC(VecRestoreArray(hi, &h_a));

    // One prefix for every instance (PETSC_OPTIONS="-contactmg_snes_vi_monitor"
    // applies to all levels); the zero tolerance is set right before it is read.
    prefix = "contactmg_";
    dm = make_dm(levels - 1);
    CMG_PETSC(SNESCreate(PETSC_COMM_SELF, &snes));
    CMG_PETSC(SNESSetOptionsPrefix(snes, prefix.c_str()));
    CMG_PETSC(SNESSetDM(snes, dm));  // before the function: it lives in the DM's DMSNES
    CMG_PETSC(SNESSetType(snes, options.method == ViMethod::rsls ? SNESVINEWTONRSLS : SNESVINEWTONSSLS));
    CMG_PETSC(SNESSetFunction(snes, f, &function, this));
    CMG_PETSC(SNESSetJacobian(snes, J, J, &jacobian, this));
    CMG_PETSC(SNESVISetVariableBounds(snes, lo, hi));
    CMG_PETSC(SNESSetConvergenceTest(snes, &converged, this, nullptr));
    bool own_zero_tolerance = false;  // petsc/vi_zero_tolerance.hh
    CMG_PETSC(set_vi_zero_tolerance(prefix, options.zero_tolerance, bound_scale, own_zero_tolerance));

    KSP ksp;
    PC pc;
    CMG_PETSC(SNESGetKSP(snes, &ksp));
    // The reduced Jacobian A_II is SPD: CG; the semismooth one D_a + D_b A is not: GMRES.
    CMG_PETSC(KSPSetType(ksp, options.method == ViMethod::rsls ? KSPCG : KSPGMRES));
    CMG_PETSC(KSPGetPC(ksp, &pc));
    if (levels > 1) {
      CMG_PETSC(PCSetType(pc, PCMG));
      CMG_PETSC(PCMGSetLevels(pc, levels, nullptr));
      CMG_PETSC(PCMGSetType(pc, PC_MG_MULTIPLICATIVE));
      CMG_PETSC(PCMGSetCycleType(pc, options.cycle_gamma == 2 ? PC_MG_CYCLE_W : PC_MG_CYCLE_V));
      CMG_PETSC(PCMGSetGalerkin(pc, PC_MG_GALERKIN_BOTH));
      // The semismooth Jacobian keeps its size: the prolongations go to PCMG
      // directly. The reduced-space method solves on the inactive set, which
      // changes from step to step (and resets the KSP when it does): PCMG
      // takes the prolongations from the DM hierarchy, whose interpolation
      // SNESVINEWTONRSLS restricts to the inactive rows and to the coarse
      // dofs with an inactive child (DMSetVI; injection = |P|).
      if (options.method == ViMethod::ssls)
        for (int k = 1; k < levels; ++k) CMG_PETSC(PCMGSetInterpolation(pc, k, interp[k]));
      CMG_PETSC(PCMGSetNumberSmooth(pc, options.smoothing));
      for (int k = 1; k < levels; ++k) {
        KSP smoother;
        PC spc;
        CMG_PETSC(PCMGGetSmoother(pc, k, &smoother));
        CMG_PETSC(KSPSetType(smoother, KSPRICHARDSON));
        CMG_PETSC(KSPGetPC(smoother, &spc));
        CMG_PETSC(PCSetType(spc, PCSOR));
      }
      KSP coarse;
      PC cpc;
      CMG_PETSC(PCMGGetCoarseSolve(pc, &coarse));
      CMG_PETSC(KSPSetType(coarse, KSPPREONLY));
      CMG_PETSC(KSPGetPC(coarse, &cpc));
      CMG_PETSC(PCSetType(cpc, PCLU));
    } else {
      CMG_PETSC(PCSetType(pc, PCLU));
    }
    CMG_PETSC(SNESSetFromOptions(snes));  // the user's PETSC_OPTIONS, and the zero tolerance above
    if (own_zero_tolerance) CMG_PETSC(clear_vi_zero_tolerance(prefix));
  }
};

PetscViSolver::PetscViSolver(const solver::BoxConstrainedProblem& problem, std::vector<Matrix> prolongations,
                             PetscViOptions options) {
  initialize();  // once per process: not part of this solver's set-up time
  const auto t0 = solver::Clock::now();
  impl_ = std::make_unique<Impl>(problem, options);
  impl_->build(prolongations);
  setup_seconds_ = solver::seconds_since(t0);
}

PetscViSolver::~PetscViSolver() = default;

std::string PetscViSolver::name() const {
  return impl_->options.method == ViMethod::rsls ? "petsc-rsls" : "petsc-ssls";
}

solver::BoxSolveResult PetscViSolver::solve(Vector& x, const solver::BoxLoopOptions& options) {
  Impl& m = *impl_;
  const solver::BoxConstrainedProblem& p = m.problem;
  if (x.size() != p.size()) throw std::invalid_argument("PetscViSolver::solve: x has the wrong size");
  m.loop = &options;
  m.result = solver::BoxSolveResult();
  m.full = x;
  for (int i = 0; i < p.size(); ++i)
    if (p.fixed()[i]) m.full[i] = p.lower()[i];
  // b on the free dofs with the Dirichlet values lifted: b_F − A_FD x_D.
  Vector xd = Vector::Zero(p.size());
  for (int i = 0; i < p.size(); ++i)
    if (p.fixed()[i]) xd[i] = m.full[i];
  const Vector lifted = p.rhs() - p.matrix() * xd;
  PetscScalar *b_a, *x_a;
  CMG_PETSC(VecGetArray(m.b, &b_a));
  CMG_PETSC(VecGetArray(m.x, &x_a));
  for (std::size_t i = 0; i < m.free.size(); ++i) {
    b_a[i] = lifted[m.free[i]];
    x_a[i] = m.full[m.free[i]];
  }
  CMG_PETSC(VecRestoreArray(m.b, &b_a));
  CMG_PETSC(VecRestoreArray(m.x, &x_a));

  const double rtol =
      m.options.linear_tolerance > 0 ? m.options.linear_tolerance : std::min(1e-6, 0.1 * options.loop.tolerance);
  KSP ksp;
  CMG_PETSC(SNESGetKSP(m.snes, &ksp));
  CMG_PETSC(KSPSetTolerances(ksp, rtol, 0.0, PETSC_DEFAULT, m.options.max_linear_iterations));
  // Only max_iterations matters for SNES's own tolerances: the convergence
  // test above replaces SNES's default one.
  CMG_PETSC(SNESSetTolerances(m.snes, 0.0, 0.0, 0.0, options.loop.max_iterations, 1000000000));
  CMG_PETSC(SNESSolve(m.snes, nullptr, m.x));
  CMG_PETSC(DMDestroyVI(m.dm));
  SNESConvergedReason reason;
  CMG_PETSC(SNESGetConvergedReason(m.snes, &reason));
  m.gather(m.x);
  x = m.full;

  solver::BoxSolveResult out = m.result;
  out.iterations = static_cast<int>(out.history.size());
  out.converged = reason > 0;
  if (!out.converged) {
    if (out.reason.empty() || reason != SNES_DIVERGED_FNORM_NAN)
      out.reason =
          std::string("SNES stopped: ") + SNESConvergedReasons[reason] +
          (reason == SNES_DIVERGED_MAX_IT ? " (" + std::to_string(options.loop.max_iterations) + " steps)" : "");
  }
  out.reason = std::string(name()) + ": " + out.reason;
  if (!out.history.empty()) {
    out.initial_norm = out.history.front().norm;
    out.final_norm = out.history.back().norm;
  }
  out.rate = solver::asymptotic_rate(out.history);
  for (std::size_t k = 1; k < out.history.size(); ++k) {
    const double J0 = out.history[k - 1].energy;
    if (out.history[k].energy > J0 + options.energy_increase_tolerance * std::fabs(J0)) ++out.energy_increases;
  }
  if (options.reference) {
    std::vector<solver::IterationRecord> h = out.history;
    for (auto& r : h) r.norm = r.error;
    out.error_rate = solver::asymptotic_rate(h);
  }
  m.loop = nullptr;
  return out;
}

}  // namespace cmg::petsc
