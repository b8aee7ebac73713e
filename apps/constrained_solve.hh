// One level of a constrained run (`problem.type = "signorini"` or
// `"obstacle"`): the parameter file's [obstacle], [contact], [[contact.pair]]
// and [solver] mapped onto a contact::ContactProblem and its solver options.
// The pipeline itself (frames, basis changes, bounds, solve, contact
// quantities) is contact/contact_problem.hh; this file only translates
// settings and turns the library's errors and warnings into messages that
// name the parameter file's keys.
#pragma once

#include <functional>
#include <memory>
#include <optional>

#include "apps/run_config.hh"
#include "contact/contact_problem.hh"
#include "grid/grid_hierarchy.hh"

namespace cmg::apps {

struct ConstrainedLevel {
  contact::Solution solution;
  contact::ContactSetupInfo setup;
  double t_setup = 0.0;      ///< transformation and solver set-up
  double t_problem = 0.0;    ///< of which the constraints (bounds, frames, mortar), before make_solver
  long solver_nonzeros = 0;  ///< of the matrix the solver saw (Tᵀ A T, rotated)
  std::optional<contact::LinearReference> linear_reference;  ///< compare_linear
};

/// The rigid obstacle of a signorini run (throws InputError on bad data).
std::shared_ptr<const contact::Obstacle> make_obstacle(const RunConfig& cfg);

/// The box solvers' options from [solver].
solver::BoxSolverOptions box_solver_options(const SolverInput& s);
/// [[contact.pair]] as the library's pair options.
contact::PairOptions pair_options(const PairInput& pin);
/// A ProblemDataError as an InputError naming the file and the key of the
/// part it concerns ([[contact.pair]] entry, [contact], [obstacle]).
[[noreturn]] void rethrow_with_key(const RunConfig& cfg, const contact::ProblemDataError& e);

/// Whether solver `name` (of a constrained problem) runs in this executable;
/// if not, the reason ("this build has no PETSc", or "run by contactmg-petsc").
bool box_solver_available(const std::string& name, std::string* why = nullptr);

/// Throws InputError (exit status 2) if cfg's constrained solver does not run here.
void check_solver_available(const RunConfig& cfg);

/// Solves one level; `previous` (may be null) is the solution of a coarser
/// level to start from (nested iteration), `reference` (global coordinates,
/// may be null) a solution to measure the error against. Throws InputError
/// for problems the data make impossible (initial penetration,
/// Dirichlet/contact conflicts), naming the key.
ConstrainedLevel solve_constrained_level(const RunConfig& cfg, const grid::GridHierarchy& hierarchy, int level,
                                         contact::LinearSystem sys,
                                         const std::shared_ptr<const contact::Obstacle>& obstacle,
                                         const contact::Solution* previous, const solver::Vector* reference,
                                         const std::function<void(const solver::IterationRecord&)>& printer);

}  // namespace cmg::apps
