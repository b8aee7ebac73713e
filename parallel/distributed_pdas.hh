// The primal-dual active-set method on a distributed problem: the parallel
// counterpart of solver/primal_dual_active_set.hh (Hintermüller, Ito &
// Kunisch, SIAM J. Optim. 13 (2002); Hüeber & Wohlmuth, CMAME 194 (2005)),
// step for step the same method, so that a comparison at any rank count
// compares the methods and not two implementations:
//
//   predict A_lo = {λ + c(x − lo) < 0}, A_hi = {λ + c(x − hi) > 0} with
//   λ = b − A x (0 on the last inactive set after the first step),
//   c_i = c · a_ii; move x_A to its bound; solve A_II δ_I = (b − A x)_I;
//   stop when the set is unchanged and ‖F‖ ≤ tolerance · s.
//
// The inner solve, in correction form on the truncated matrix Â (rows and
// columns of A ∪ fixed cut, a unit-scale diagonal kept there, the pattern
// of A kept so that every step reuses the symbolic work):
//
//   direct     "pdas-direct": MUMPS's Cholesky (PCCHOLESKY, MATSOLVERMUMPS)
//              on all ranks —
//              CHOLMOD's place in the serial solver; one analysis, a numeric
//              factorisation per step;
//   multigrid  "pdas-mg": CG preconditioned by one V-cycle of
//              DistributedMultigridSolver on Â (the truncated hierarchy by
//              MatPtAP), stopped by the Eisenstat–Walker forcing term of the
//              serial solver (choice 2, the same constants).
//
// Active sets are compared through a 64-bit hash of (global dof, side)
// summed over the ranks, so cycling is detected as in the serial solver.
// Collective throughout.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "parallel/communication.hh"
#include "parallel/distributed_multigrid.hh"

namespace cmg::parallel {

struct DistributedPdasOptions {
  enum class Inner { direct, multigrid };
  Inner inner = Inner::direct;
  double c = 1.0;  ///< relative to diag A, as solver::PdasOptions::c
  int max_steps = 100;
  /// Stop on ‖F(x)‖₂ ≤ tolerance · s, s = ‖(b − A x_D)_free‖₂, with an unchanged set.
  double tolerance = 1e-10;
  double forcing_max = 1e-3, forcing_gamma = 0.9, forcing_exponent = 2.0;
  int inexact_revisits = 2;
  int cycle_smoothing = 2;  ///< the preconditioning cycle (multigrid)
  int cycle_gamma = 1;
  int max_inner_iterations = 200;
  double divergence_factor = 1e12;
};

/// "pdas-direct" / "pdas-mg".
const char* name(DistributedPdasOptions::Inner inner);

struct DistributedPdasResult {
  int iterations = 0;  ///< steps (linear solves)
  bool converged = false;
  std::string reason;
  double scale = 0.0;                 ///< s
  std::vector<double> kkt;            ///< ‖F(x_k)‖ / s, k = 0..iterations
  std::vector<double> energies;       ///< J(x_k) (not monotone: x_k is infeasible in general)
  std::vector<long> active;           ///< |A_lo| + |A_hi| of step k (k = 1..)
  std::vector<long> changes;          ///< dofs that changed side before step k
  std::vector<int> inner_iterations;  ///< CG iterations of step k (multigrid; −1 direct)
  long inner_not_converged = 0;
  double setup_seconds = 0, truncation_seconds = 0, inner_seconds = 0, solve_seconds = 0;
  CommunicationCount communication;  ///< this rank's, during the solve
};

class DistributedPrimalDualActiveSet {
 public:
  /// The system is lent (it must outlive the solver); lower/upper per owned
  /// dof, lower = upper at fixed dofs. The multigrid variant uses the levels
  /// of h up to `level` (−1: the finest). Collective; set-up here (the
  /// truncated matrix's storage, the MUMPS analysis or the hierarchy).
  DistributedPrimalDualActiveSet(const DistributedGridHierarchy& h, const DistributedLinearSystem& system,
                                 std::vector<double> lower, std::vector<double> upper,
                                 DistributedPdasOptions options = {}, int level = -1);
  ~DistributedPrimalDualActiveSet();
  DistributedPrimalDualActiveSet(const DistributedPrimalDualActiveSet&) = delete;
  DistributedPrimalDualActiveSet& operator=(const DistributedPrimalDualActiveSet&) = delete;

  /// Runs PDAS from x (fixed dofs set to their values first). x is the last
  /// iterate, converged or not. Collective.
  DistributedPdasResult solve(Vec x);
  std::string name() const { return parallel::name(options_.inner); }

 private:
  struct State;
  void predict(Vec x, Vec lambda, bool newton_multiplier, State& st) const;
  double kkt_norm(Vec x, Vec lambda) const;
  bool solve_step(Vec x, double target, State& st, DistributedPdasResult& res);
  bool stop_before_step(int k, State& st, DistributedPdasResult& res) const;
  double forcing_target(int k, State& st) const;

  const DistributedGridHierarchy& h_;
  const DistributedLinearSystem& system_;
  std::vector<double> lower_, upper_, diag_;
  DistributedPdasOptions options_;
  std::vector<signed char> side_;      // −1 lower, +1 upper, 0 inactive or fixed
  DistributedLinearSystem truncated_;  // Â, its right-hand side, the mask A ∪ fixed
  double mean_diagonal_ = 1.0;
  std::unique_ptr<DistributedMultigridSolver> cycle_;  // multigrid
  Handle<KSP> direct_;                                 // direct
  double setup_seconds_ = 0.0;
};

}  // namespace cmg::parallel
