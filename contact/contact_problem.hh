// The contact pipeline as a library object (DESIGN.md, "The discrete
// problem"): one level of a grid hierarchy with its assembled linear system,
// plus the constraints — a rigid obstacle (Signorini, rotated nodal frames),
// mortar pairs between deformable bodies (Wohlmuth & Krause's basis change,
// dual multipliers; glued pairs on every level of the hierarchy), or the
// bounds of a scalar obstacle problem — turned into the box-constrained
// problem of solver/ and solved by any registered box solver.
//
//   ContactProblem p(hierarchy, level, assemble_elasticity(...));
//   p.add_obstacle(make_plane_obstacle(...), {{"contact"}});
//   Solution s = p.solve("tnnmg", options);   // s.u in global coordinates
//
// The order of the steps (pairs ordered so that each pair's condition stays
// exact, basis changes before rotations, the finest prolongation T⁻¹P, the
// coarse glued changes P̂_l = T_l⁻¹ P_l T_{l−1}) lives here and nowhere else.
// The library prints nothing: warnings and summaries come back as data.
// Errors in the data throw ProblemDataError, naming the part of the problem
// (the pair, the obstacle) so that a caller can point at its own input.
#pragma once

#include <array>
#include <functional>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "contact/assembly.hh"
#include "contact/expression.hh"
#include "contact/mortar_pairs.hh"
#include "contact/obstacle.hh"
#include "contact/signorini.hh"
#include "contact/transformed_system.hh"
#include "grid/grid_hierarchy.hh"
#include "solver/box_solver.hh"
#include "transfer/mortar_coupling.hh"
#include "transfer/surface.hh"

namespace cmg::contact {

/// The part of a problem's data an error or warning is about.
enum class ProblemPart {
  obstacle,  ///< the rigid obstacle and its contact boundary
  pair,      ///< one mortar pair (index)
  pairs,     ///< the pairs together (their order, coarse levels)
  bounds,    ///< the bounds of a scalar obstacle problem
  data       ///< the load or bounds as numbers (NaN)
};

/// An error in the data of a contact problem. what() names the part
/// ("pair 1 (top / bottom): ..."); message() is the text without it, for
/// callers that name the part in their own terms (a parameter file's key).
class ProblemDataError : public std::runtime_error {
 public:
  ProblemDataError(ProblemPart part, int index, std::string entity, const std::string& message);
  ProblemPart part() const { return part_; }
  int index() const { return index_; }  ///< the pair (ProblemPart::pair), else −1
  const std::string& message() const { return message_; }

 private:
  ProblemPart part_;
  int index_;
  std::string message_;
};

struct ProblemWarning {
  ProblemPart part;
  int index = -1;       ///< the pair, else −1
  std::string message;  ///< without the part's name
};

/// A rigid obstacle in contact with boundaries of the body (Signorini).
struct ObstacleContactOptions {
  std::vector<std::string> boundaries;  ///< boundary (physical) names of the contact surface
  SignoriniOptions signorini;           ///< search distance, initial penetration
};

struct ContactSolveOptions {
  int max_iterations = 100;
  /// Stop on ‖x_k − x_{k−1}‖_A ≤ tolerance · ‖x_k‖_A (relative to the
  /// iterate, so that a nested start is not over-solved; PDAS: ‖F‖/s).
  double tolerance = 1e-8;
  /// With a start (`initial`, the prolongated coarser solution): stop on the
  /// discretization criterion instead (solver::LoopOptions::discretization_stop);
  /// without one, `tolerance` applies.
  bool discretization_stop = false;
  double discretization_fraction = 0.1;
  /// Start (global coordinates, size n_dofs; fixed dofs are set to their
  /// values); empty: zero.
  solver::Vector initial;
  /// A reference solution (global coordinates): adds the energy error to
  /// the history and Solution::reference_error.
  solver::Vector reference;
  std::function<void(const solver::IterationRecord&)> on_iteration;
};

struct Solution {
  int level = 0;
  solver::Vector u;               ///< displacement (or scalar solution), global coordinates
  solver::BoxSolveResult result;  ///< history, stop reason, rate
  double energy = 0.0;            ///< physical energy ½uᵀKu − fᵀu
  long n_active = 0;              ///< non-fixed dofs at a bound
  solver::DofMask active;         ///< per dof (solver coordinates: normal components)
  /// Rigid obstacle and contact pairs, merged (glued pairs have none).
  std::optional<ContactSummary> contact;
  std::vector<int> contact_nodes;  ///< mesh node of each summary entry
  double reference_error = -1.0;   ///< ‖x − x_ref‖_A / ‖x_ref‖_A with a reference, else −1
  double solve_seconds = 0.0;
  std::vector<std::pair<std::string, double>> phase_seconds;  ///< the solver's phases (TNNMG)
};

/// Set-up figures of the transformed system.
struct ContactSetupInfo {
  double seconds = 0.0;                       ///< the whole transformation
  double mortar_seconds = 0.0;                ///< mortar couplings and basis changes (inside seconds)
  double coupling_seconds = 0.0;              ///< of which the couplings (search, integration)
  std::vector<std::string> mortar_summaries;  ///< MortarCoupling::summary() per pair, finest level
  std::vector<ProblemWarning> warnings;
};

/// The unconstrained solve of the same transformed system (what contact costs).
struct LinearReference {
  solver::SolveResult result;
  double setup_seconds = 0.0, solve_seconds = 0.0, energy = 0.0;
};

class ContactProblem {
 public:
  /// `system` is assembled on hierarchy.level(level) (levels 0..level give
  /// the multigrid hierarchy); the hierarchy is lent.
  ContactProblem(const grid::GridHierarchy& hierarchy, int level, LinearSystem system);
  ContactProblem(grid::GridHierarchy&&, int, LinearSystem) = delete;  // would dangle

  /// Before the first call to system() / solve(): the constraints.
  void add_obstacle(std::shared_ptr<const Obstacle> obstacle, ObstacleContactOptions options);
  void add_pair(PairOptions pair);
  /// Scalar obstacle problem: lower ≤ u ≤ upper at every free node.
  void set_bounds(std::optional<Expression> lower, std::optional<Expression> upper);

  /// The system in solver coordinates (built on first use).
  const TransformedSystem& system();
  const ContactSetupInfo& setup_info();

  /// The rigid-body modes (constants for scalar problems) on the dofs of the
  /// coarsest level, in the coordinates the solver's hierarchy has there.
  std::shared_ptr<const Eigen::MatrixXd> coarsest_near_null();
  /// A registered box solver on system() with its prolongations. Where the
  /// options ask for algebraic levels below the coarsest mesh level
  /// (MultigridOptions::algebraic) without a near-null space, the rigid-body
  /// modes of the coarsest level are given (coarsest_near_null()).
  std::unique_ptr<solver::BoxSolver> make_solver(const std::string& name, const solver::BoxSolverOptions& options = {});
  Solution solve(solver::BoxSolver& solver, const ContactSolveOptions& options = {});
  Solution solve(const std::string& solver_name, const solver::BoxSolverOptions& solver_options = {},
                 const ContactSolveOptions& options = {});
  /// The same transformed system without its bounds, by linear multigrid
  /// (the cycle of `multigrid`, the stop criterion of `options`).
  LinearReference solve_without_constraints(const solver::MultigridOptions& multigrid,
                                            const ContactSolveOptions& options);

  /// Nested iteration: the solution of a coarser level prolongated to this
  /// one (global coordinates, Dirichlet values set): a start for solve().
  solver::Vector prolongate(const Solution& coarser) const;

  int level() const { return level_; }
  const grid::Mesh& mesh() const { return hierarchy_.level(level_); }
  long n_dofs() const { return n_dofs_; }
  int block_size() const { return block_size_; }

 private:
  void build();
  void build_pairs();
  void check_rigid_modes(const std::vector<std::array<transfer::Surface, 2>>& surfaces) const;
  void build_obstacle();
  void build_bounds();
  void summarize(const solver::Vector& x, Solution& s) const;
  void check_unconstrained_slave_nodes(const solver::Vector& u) const;
  void check_unconstrained_obstacle_nodes(const solver::Vector& u) const;
  void warn(ProblemPart part, int index, std::string message);
  std::string pair_name(int k) const;
  void require_unbuilt(const char* what) const;

  const grid::GridHierarchy& hierarchy_;
  int level_;
  long n_dofs_;
  int block_size_;
  double extent_ = 0.0;                               // length scale of the mesh, for gap and overlap tolerances
  LinearSystem input_;                                // until build(): then moved into the transformed system
  std::shared_ptr<const Eigen::MatrixXd> near_null_;  // coarsest_near_null(), computed once
  std::shared_ptr<const Obstacle> obstacle_;
  ObstacleContactOptions obstacle_options_;
  std::vector<PairOptions> pairs_;
  std::vector<std::array<transfer::Surface, 2>> pair_surfaces_;  // slave, master of each pair (reference configuration)
  std::optional<Expression> lower_, upper_;
  std::unique_ptr<TransformedSystem> system_;
  ContactSetupInfo info_;
};

}  // namespace cmg::contact
