// One level of a constrained run (`problem.type = "signorini"` or
// `"obstacle"`): turn the assembled linear system into the box-constrained
// problem of solver/ (rotated local frames for Signorini contact, DESIGN.md
// "The discrete problem"), solve it with TNNMG, the truncated monotone
// multigrid or projected Gauss-Seidel, and read off the contact quantities.
#pragma once

#include <functional>
#include <memory>
#include <optional>

#include "apps/run_config.hh"
#include "contact/assembly.hh"
#include "contact/obstacle.hh"
#include "contact/signorini.hh"
#include "grid/grid_hierarchy.hh"
#include "solver/box_loop.hh"

namespace cmg::apps {

struct ConstrainedLevel {
  solver::BoxSolveResult result;
  double t_setup = 0.0, t_solve = 0.0;
  double t_mortar = 0.0;  ///< building the mortar couplings and basis changes (inside t_setup)
  double t_mortar_coupling = 0.0;  ///< of which the couplings (search, integration)
  std::vector<std::string> mortar_summaries;  ///< MortarCoupling::summary() per pair
  solver::Vector x;  ///< solution in global coordinates
  double energy = 0.0;
  long n_active = 0;
  double reference_error = -1.0;  ///< ‖x − x_ref‖_A / ‖x_ref‖_A with a reference, else −1
  solver::DofMask active;  ///< per dof, at a bound (local coordinates)
  std::optional<contact::ContactSummary> contact;  ///< signorini only
  std::vector<int> contact_nodes;                  ///< node of each summary entry
  std::optional<solver::SolveResult> linear_reference;  ///< compare_linear: the unconstrained solve
  double linear_reference_seconds = 0.0, linear_reference_setup_seconds = 0.0;
  double linear_reference_energy = 0.0;
  std::vector<double> tnnmg_phase_seconds;         ///< tnnmg: {smoothing, linear, truncation, line search}
};

/// The rigid obstacle of a signorini run (throws InputError on bad data).
std::unique_ptr<contact::Obstacle> make_obstacle(const RunConfig& cfg);

/// `sys` is consumed (its matrix is rotated in place). `initial` (global
/// coordinates, may be null) is the start, e.g. a prolongated coarser
/// solution. Throws InputError for problems the data make impossible
/// (initial penetration, Dirichlet/contact conflicts).
ConstrainedLevel solve_constrained_level(const RunConfig& cfg, const grid::GridHierarchy& hierarchy, int level,
                                         contact::LinearSystem& sys, const contact::Obstacle* obstacle,
                                         const solver::Vector* initial, const solver::Vector* reference,
                                         const std::function<void(const solver::IterationRecord&)>& printer);

}  // namespace cmg::apps
