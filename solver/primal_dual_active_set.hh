// The primal-dual active-set method (PDAS) for box-constrained quadratic
// problems: the classical competitor of monotone multigrid (DESIGN.md
// "Algorithms"). Hintermüller, Ito & Kunisch, The primal-dual active set
// strategy as a semismooth Newton method, SIAM J. Optim. 13 (2002); Hüeber &
// Wohlmuth, A primal-dual active set strategy for non-linear multibody
// contact problems, Comput. Methods Appl. Mech. Engrg. 194 (2005).
//
// PDAS is semi-smooth Newton on the complementarity function
//
//     F_i(x) = λ_i − max(0, λ_i + c_i (x_i − hi_i)) − min(0, λ_i + c_i (x_i − lo_i)),
//
// with the multiplier λ = b − A x (λ ≤ 0 at the lower bound, ≥ 0 at the
// upper bound, 0 at free dofs in the solution). One step: predict
// A_lo = {λ + c(x − lo) < 0}, A_hi = {λ + c(x − hi) > 0}, I = the rest; set
// x_A to its bound and solve A_II x_I = b_I − A_IA x_A. After a step the
// Newton multiplier is λ_A = (b − A x)_A and λ_I = 0 — b − A x on I is only
// the error of the inner solve, so the prediction does not use it (with
// CHOLMOD it is round-off anyway). Since x_A then sits on its bound, c only
// matters for the first prediction, from the initial guess; afterwards the
// method is Newton-min on the linear complementarity problem. It stops when
// the predicted set equals the current one and ‖F‖ ≤ tolerance, where ‖F‖
// is measured with the full residual b − A x.
//
// Convergence is not global: HIK 2002 prove it for M-matrices, but for a
// general SPD A (elasticity, P1 on obtuse meshes, higher-order stencils with
// positive off-diagonals) the active set can cycle (Ben Gharbia & Gilbert,
// Math. Program. 134 (2012), for P-matrices). The solver therefore detects
// a repeated active set, divergence and the step limit and says so in the
// result; it never falls back to another method.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "solver/box_problem.hh"
#include "solver/cg.hh"
#include "solver/direct_solver.hh"
#include "solver/linear_multigrid.hh"
#include "solver/solve_result.hh"

namespace cmg::solver {

struct PdasOptions {
  /// Inner linear solver: `cholmod` ("pdas-cholmod") factorises the reduced
  /// system exactly each step, reusing one symbolic analysis; `multigrid`
  /// ("pdas-mg") solves it inexactly by CG with a truncated linear multigrid
  /// V-cycle as preconditioner.
  enum class Inner { cholmod, multigrid };
  Inner inner = Inner::cholmod;
  /// Complementarity parameter, relative to the diagonal: dof i uses
  /// c_i = c · A_ii, so that λ_i / c_i is a Jacobi correction and c = 1
  /// predicts the first active set from x₀ + λ₀ / A_ii (one Jacobi step),
  /// independently of mesh size and material; large c predicts it from the
  /// bound violation of x₀ alone. It also weighs the primal part of ‖F‖.
  /// Must be > 0.
  double c = 1.0;
  int max_steps = 100;
  /// Stop on ‖F(x)‖₂ ≤ tolerance · s with an unchanged active set, where
  /// s = ‖(b − A x_D)_free‖₂ is the load including the lifted Dirichlet
  /// values x_D (if that is zero: s = ‖F(x₀)‖, or 1 if both are).
  double tolerance = 1e-10;
  /// s = ‖F(x₀)‖ instead (when positive): a relative reduction of the
  /// initial residual, as an inner solver of an outer Newton or SQP loop
  /// needs — there b holds the contact reactions of the current state, so
  /// ‖b_free‖ says nothing about how far x₀ = 0 is from the step.
  bool relative_to_initial = false;
  /// ‖F‖ above this multiple of max(s, ‖F(x₀)‖), or a NaN, counts as divergence.
  double divergence_factor = 1e12;

  // --- inexact inner solves (multigrid) ---
  /// Eisenstat & Walker (SIAM J. Sci. Comput. 17, 1996), choice 2: the inner
  /// residual must satisfy ‖r_I‖ ≤ η_k ‖F_{k−1}‖ with
  /// η_k = min(η_max, γ (‖F_{k−1}‖ / ‖F_{k−2}‖)^α), safeguarded by
  /// η_k ≥ γ η_{k−1}^α when that exceeds 0.1, and never asking for more than
  /// 0.1 · tolerance · s (no oversolving at the end). A step whose active
  /// set did not change is solved to that final accuracy at once. PDAS needs
  /// tighter inner solves than smooth Newton: a crude iterate predicts a
  /// wrong active set, which costs whole steps (2D contact with trust-region
  /// boxes, 33²: 14 steps with η_max = 0.1, 5 with 1e-3; exact solves 4).
  double forcing_max = 1e-3;
  double forcing_gamma = 0.9;
  double forcing_exponent = 2.0;
  /// max_iterations per inner solve (its tolerance is set from the forcing
  /// term). Reaching it is not fatal (the step stays an inexact Newton step);
  /// the result counts such solves.
  CgOptions cg;
  /// The preconditioning cycle (block_size is taken from the problem). Keep
  /// it symmetric (symmetric sweeps, pre = post) for CG.
  MultigridOptions linear;
  TruncationUpdate truncation_update = TruncationUpdate::incremental;
  /// With inexact solves a step does not depend on the active set alone, so
  /// one revisit of an earlier set is not yet proof of a cycle: the set must
  /// come back this many times. (With exact solves the first revisit is.)
  int inexact_revisits = 2;

  /// The CHOLMOD solver of `cholmod` (the coarse solver of `multigrid` is in `linear`).
  DirectSolverOptions direct;
};

/// "pdas-cholmod" / "pdas-mg", and back (throws std::invalid_argument for other names).
const char* name(PdasOptions::Inner inner);
PdasOptions::Inner pdas_inner_from_name(const std::string& name);

/// Why a solve stopped.
enum class PdasStop {
  converged,      ///< active set unchanged and ‖F‖ ≤ tolerance
  cycling,        ///< an earlier active set came back: the iteration would repeat
  max_steps,      ///< step limit reached
  diverged,       ///< ‖F‖ blew up or became NaN/inf
  stagnated,      ///< exact solve, set unchanged, but ‖F‖ > tolerance (inner solve inaccurate)
  inner_failure,  ///< the reduced system could not be solved (not SPD, CG breakdown)
};
const char* name(PdasStop stop);

/// Phase times of one solve (seconds). CHOLMOD analysis and multigrid
/// hierarchy set-up happen at construction and are in PrimalDualActiveSet::setup_seconds().
struct PdasTimings {
  double matrix = 0.0;         ///< forming the reduced matrix values (cholmod)
  double factorization = 0.0;  ///< numeric factorisations (cholmod)
  double truncation = 0.0;     ///< LinearMultigrid::set_truncation (multigrid)
  double inner_solve = 0.0;    ///< triangular solves (cholmod) or preconditioned CG (multigrid)
  double total = 0.0;          ///< the whole solve, including residuals and active sets
};

/// Per-step details beyond IterationRecord.
struct PdasStepInfo {
  long lower = 0, upper = 0;    ///< sizes of A_lo and A_hi
  double infeasibility = 0.0;   ///< largest bound violation of x_k
  double forcing = 0.0;         ///< η_k (multigrid; 0: solved to the final tolerance, or exact)
  bool inner_converged = true;  ///< the inner CG met its tolerance
  double factorization_seconds = 0.0, inner_seconds = 0.0;
};

/// history[0] is the initial guess, history[k] step k: norm = ‖F(x_k)‖ / s,
/// rate = norm ratio, energy = J(x_k) (x_k is infeasible in general, so J is
/// not monotone), active = |A_lo| + |A_hi| used in step k, active_changes =
/// dofs that changed side (inactive/lower/upper) compared with step k−1,
/// inner_iterations = CG iterations (multigrid) or −1 (cholmod).
/// steps[k − 1] belongs to history[k]. iterations = number of steps (linear solves).
struct PdasResult : SolveResult {
  PdasStop stop = PdasStop::max_steps;
  double scale = 0.0;            ///< s of PdasOptions::tolerance
  double infeasibility = 0.0;    ///< of the returned x (≤ round-off on convergence)
  int cycle_first_step = -1;     ///< on cycling: the earlier step with the same active set
  long inner_iterations = 0;     ///< CG iterations of all steps
  long inner_not_converged = 0;  ///< inner solves that stopped at max_iterations
  PdasTimings timings;
  std::vector<PdasStepInfo> steps;
};

/// Ownership: the problem is lent (its matrix must outlive the solver); the
/// prolongations (dof level, blocks expanded, as for LinearMultigrid) are
/// owned and used by the multigrid variant only (empty: the "multigrid" is
/// one CHOLMOD solve of the truncated system per CG iteration). Construction
/// does the set-up that every solve reuses: the CHOLMOD symbolic analysis of
/// the pattern of A, or the Galerkin hierarchy. Throws std::invalid_argument
/// for c ≤ 0 or a non-positive diagonal at a free dof, std::runtime_error if
/// the set-up fails.
///
/// Limitations: no globalisation (by design: it is the plain method the
/// comparison studies need); the cholmod variant factorises a matrix of the
/// full size every step (the reduced system is embedded with decoupled rows,
/// diagonal A_ii, at active dofs so that the pattern never changes); in the
/// multigrid variant a huge active set (large c in the first step) can leave
/// the truncated coarse basis functions linearly dependent, a singular coarse
/// matrix that is reported as an inner failure. Not thread-safe.
class PrimalDualActiveSet {
 public:
  PrimalDualActiveSet(const BoxConstrainedProblem& problem, std::vector<Matrix> prolongations = {},
                      PdasOptions options = {});
  PrimalDualActiveSet(BoxConstrainedProblem&&, std::vector<Matrix> = {}, PdasOptions = {}) = delete;
  ~PrimalDualActiveSet();

  /// Runs PDAS from x (fixed dofs are set to their value first). On return x
  /// is the last iterate, whether converged or not — check the result.
  PdasResult solve(Vector& x) { return solve(x, {}); }
  /// The same, calling `monitor` on every history row before it is stored,
  /// with the iterate it belongs to (to add e.g. the error to a reference).
  using Monitor = std::function<void(IterationRecord&, const Vector& x)>;
  PdasResult solve(Vector& x, const Monitor& monitor);
  /// Replaces max_steps and tolerance of the options (checked as at construction).
  void set_stop_criterion(int max_steps, double tolerance);

  /// Side of each dof in the last active set: −1 lower, +1 upper, 0 inactive
  /// or fixed.
  const std::vector<signed char>& active_sides() const { return side_; }
  /// The last active set as a mask (A_lo ∪ A_hi, fixed dofs excluded).
  void active_set(DofMask& active) const;

  std::string name() const { return solver::name(options_.inner); }
  const PdasOptions& options() const { return options_; }
  /// CHOLMOD analysis or multigrid hierarchy construction.
  double setup_seconds() const { return setup_seconds_; }

 private:
  struct StepOutcome {
    bool ok = true;
    std::string error;
    int inner_iterations = -1;
    bool inner_converged = true;
  };
  void predict(const Vector& x, const Vector& lambda, bool newton_multiplier, std::vector<signed char>& side) const;
  double kkt_norm(const Vector& x, const Vector& lambda) const;
  std::uint64_t hash(const std::vector<signed char>& side) const;
  void bound_values(Vector& w) const;  // bounds at fixed/active dofs, 0 elsewhere
  struct SolveState;                   // the loop state of one solve (primal_dual_active_set.cc)
  void begin_solve(Vector& x, SolveState& st);
  void record_row(int k, const Vector& x, long active, long changes, long inner, SolveState& st) const;
  bool stop_before_step(int k, SolveState& st) const;
  double forcing_term(int k, SolveState& st) const;
  bool take_step(int k, Vector& x, SolveState& st);
  StepOutcome solve_exact(Vector& x, PdasStepInfo& info, PdasTimings& t);
  StepOutcome solve_inexact(Vector& x, double target, PdasStepInfo& info, PdasTimings& t);

  const BoxConstrainedProblem& problem_;
  PdasOptions options_;
  Vector diag_;     // A_ii (1 at fixed dofs without a positive one)
  DofMask masked_;  // fixed or active: the rows of x set to a bound
  std::vector<signed char> side_;
  // cholmod
  Matrix reduced_;  // pattern of A, identity-like rows/columns at masked dofs
  DirectSolver direct_;
  // multigrid
  std::unique_ptr<LinearMultigrid> mg_;
  Vector w_, rhs_, y_;
  double setup_seconds_ = 0.0;
};

/// The Eisenstat–Walker forcing term η_k of step k's inexact inner solve
/// (their choice 2, safeguarded): η = γ (‖F_k‖/‖F_{k−1}‖)^α, raised to
/// γ η_{k−1}^α when that exceeds 0.1, at most forcing_max (also at k = 1);
/// 0 for an unchanged active set after the first step (the Newton system is
/// then the linear problem whose solution is the answer: solve it to the
/// final tolerance instead of creeping towards it). Shared by the serial and
/// the distributed PDAS.
double eisenstat_walker_forcing(int k, double f, double f_prev, double eta_prev, bool set_changed, double forcing_max,
                                double gamma, double exponent);

}  // namespace cmg::solver
