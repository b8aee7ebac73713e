// One interface for every solver of a BoxConstrainedProblem, and a registry
// by name, so that a comparison study is a loop over names (DESIGN.md,
// "Algorithms"; the iteration-step / loop / monitor split of dune-solvers).
//
// The monotone methods (TNNMG, Kornhuber's truncated monotone multigrid,
// projected block Gauss-Seidel) are IterationSteps driven by solve_box_loop;
// the primal-dual active-set method runs its own Newton loop. Behind
// BoxSolver both take the same stop criterion (BoxLoopOptions: iterations,
// tolerance, the per-iteration monitor, an optional reference solution) and
// return the same BoxSolveResult (history, stop reason, rate, energy
// increases), so results and tables are comparable row by row.
//
// Names: "tnnmg", "mmg", "pgs", "pdas-cholmod", "pdas-mg", plus those a
// program registers at start-up (register_box_solver: the PETSc peers
// "petsc-rsls", "petsc-ssls" of petsc/, which only contactmg-petsc links).
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "solver/box_loop.hh"
#include "solver/monotone_multigrid.hh"
#include "solver/primal_dual_active_set.hh"
#include "solver/projected_gauss_seidel.hh"
#include "solver/tnnmg.hh"

namespace cmg::solver {

/// The options of every registered solver; each solver reads its own part.
struct BoxSolverOptions {
  TnnmgOptions tnnmg;
  MonotoneMultigridOptions mmg;
  /// pgs: one symmetric sweep per iteration.
  ProjectedGaussSeidelOptions pgs{1, SweepDirection::symmetric};
  /// pdas-*: `inner` is set from the name; max_steps and tolerance come
  /// from the BoxLoopOptions of solve().
  PdasOptions pdas;
  /// tnnmg, mmg, pgs: replaces the finest smoother's diagonal blocks (e.g.
  /// an ℓ1-dominated diagonal for processor-block sweeps); empty: A's own.
  std::optional<BlockDiagonal> smoother_diagonal;
  /// tnnmg: a user-defined inexact solve of the truncated linear problem
  /// (called once per solver built); empty: the built-in one of `tnnmg`.
  std::function<std::unique_ptr<LinearCorrection>()> linear_correction;
};

class BoxSolver {
 public:
  virtual ~BoxSolver() = default;
  /// Solves from x (fixed dofs set to their value, monotone methods project
  /// x onto the box first); on return x is the last iterate, converged or
  /// not — check the result.
  virtual BoxSolveResult solve(Vector& x, const BoxLoopOptions& options) = 0;
  /// The registry name ("tnnmg", ...).
  virtual std::string name() const = 0;
  /// Seconds of the set-up done at construction (hierarchy, analysis).
  double setup_seconds() const { return setup_seconds_; }
  /// Wall time of named phases summed over all iterations so far (TNNMG:
  /// smoothing, linear_cycle, truncation, line_search); empty if unknown.
  virtual std::vector<std::pair<std::string, double>> phase_seconds() const { return {}; }

 protected:
  double setup_seconds_ = 0.0;
};

/// A monotone IterationStep behind the BoxSolver interface (owned).
class IterativeBoxSolver : public BoxSolver {
 public:
  IterativeBoxSolver(std::string name, const BoxConstrainedProblem& problem, std::unique_ptr<IterationStep> step,
                     double setup_seconds = 0.0);
  IterativeBoxSolver(std::string, BoxConstrainedProblem&&, std::unique_ptr<IterationStep>, double = 0.0) = delete;
  BoxSolveResult solve(Vector& x, const BoxLoopOptions& options) override;
  std::string name() const override { return name_; }
  std::vector<std::pair<std::string, double>> phase_seconds() const override;
  IterationStep& step() { return *step_; }

 private:
  std::string name_;
  const BoxConstrainedProblem& problem_;
  std::unique_ptr<IterationStep> step_;
};

/// The primal-dual active-set method behind the BoxSolver interface. PDAS is
/// not monotone: the result counts its energy increases honestly, and its
/// history norm is the KKT residual ‖F‖/s, not a correction norm.
class PdasBoxSolver : public BoxSolver {
 public:
  PdasBoxSolver(const BoxConstrainedProblem& problem, std::vector<Matrix> prolongations, PdasOptions options);
  PdasBoxSolver(BoxConstrainedProblem&&, std::vector<Matrix>, PdasOptions) = delete;
  BoxSolveResult solve(Vector& x, const BoxLoopOptions& options) override;
  std::string name() const override { return pdas_.name(); }
  /// The details of the last solve (per-step info, timings, stop kind).
  const PdasResult& last_result() const { return last_; }
  PrimalDualActiveSet& pdas() { return pdas_; }

 private:
  const BoxConstrainedProblem& problem_;
  PrimalDualActiveSet pdas_;
  PdasResult last_;
};

/// Builds a solver registered by a program (same arguments as make_box_solver).
using BoxSolverFactory = std::function<std::unique_ptr<BoxSolver>(
    const BoxConstrainedProblem& problem, std::vector<Matrix> prolongations, const BoxSolverOptions& options)>;

/// Adds `name` to the registry (after the built-in names; registering a name
/// again replaces its factory). Not thread-safe: call it at start-up.
void register_box_solver(const std::string& name, BoxSolverFactory factory);

/// The registered names, in the order of a default comparison study.
const std::vector<std::string>& box_solver_names();
bool is_box_solver(const std::string& name);

/// The solver `name` on `problem` (lent: it and its matrix must outlive the
/// solver) with the multigrid hierarchy `prolongations` (P_1..P_L in solver
/// coordinates, owned; ignored by pgs). Throws std::invalid_argument for an
/// unknown name (listing the known ones) and whatever the solver's
/// construction throws (a singular coarse matrix, c ≤ 0, ...).
std::unique_ptr<BoxSolver> make_box_solver(const std::string& name, const BoxConstrainedProblem& problem,
                                           std::vector<Matrix> prolongations, const BoxSolverOptions& options = {});
std::unique_ptr<BoxSolver> make_box_solver(const std::string&, BoxConstrainedProblem&&, std::vector<Matrix>,
                                           const BoxSolverOptions& = {}) = delete;

}  // namespace cmg::solver
