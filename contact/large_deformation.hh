// Contact of a hyperelastic body with a rigid obstacle at large
// deformation: load stepping around an outer trust-region SQP loop whose
// inner problem is the box-constrained quadratic model, solved by any box
// solver of solver/ (TNNMG by default). Youett, Sander & Kornhuber, "A
// globally convergent filter–trust-region method for large deformation
// contact problems", SIAM J. Sci. Comput. 41 (2019) B114–B138; the level-set
// constraint of the seed `multibody-contact-monotone-multigrid-abstract.txt`.
//
// One outer step at the state u (Dirichlet dofs at their values):
//  1. the model m(δ) = ∇E(u)ᵀδ + ½δᵀ∇²L(u)δ, E = stored energy − loads
//     (hyperelastic_energy.hh), on the linear stiffness pattern, with the
//     Hessian of the Lagrangian L = E − Σ_p λ_p d(y_p): ∇²E − Σ λ_p ∇²d,
//     the obstacle's curvature in the diagonal blocks of the touching
//     nodes (those of the last model's active set or on the obstacle),
//     λ_p ≥ 0 the reaction along the normal from the residual at u (the
//     multiplier at a solution). Without it the last outer steps against a
//     curved obstacle converge linearly (a ball indenting and sliding over
//     a cube: 35 outer iterations against 16, the last step over the one
//     before 0.36 against 1.8e-5); ρ and the filter then measure L, not E,
//     so that a step sliding along the tangent plane, which lifts a node
//     off a convex obstacle by ½δᵀ∇²dδ, is judged by the function the
//     model models (Ulbrich, Ulbrich & Vicente's Lagrangian filter against
//     the Maratos effect). LargeDeformationOptions::obstacle_curvature;
//  2. the constraint linearised at the deformed positions y_p = x_p + u_p
//     of the contact nodes: d(y_p) + ∇d(y_p)·δ_p ≥ 0, i.e. n_p·δ_p ≤ g_p
//     with n_p = −∇d/|∇d| and g_p = d/|∇d| in the nodal frame of n_p (the
//     SignoriniContact of signorini.hh, built from these normals and gaps);
//  3. the ∞-norm trust region |δ_i| ≤ Δ in the nodal frames, intersected
//     with the linearised constraint; where a node penetrates deeper than Δ
//     (g_p < −Δ: an empty box) its normal component is set to −Δ, the
//     largest move towards feasibility the region allows;
//  4. the box-constrained model solved from δ = 0 on the multigrid
//     hierarchy of the mesh (prolongations rotated at the finest level);
//  5. acceptance by a filter on (θ, E), θ = max_p max(0, −d(y_p)) the
//     infeasibility (Fletcher & Leyffer; Youett et al. §4): a trial state
//     with an inverted cell (energy +∞) is rejected; a trial must improve
//     on the current pair and every filter entry in θ or in E (by margins)
//     and keep θ ≤ θ_max; then, when the model's decrease outweighs the
//     current infeasibility (f-type: θ ≈ 0 or pred ≥ θ × the model's force
//     scale) it must also pass ρ = ared/pred ≥ η, else (θ-type: a
//     restoration step, e.g. a moving obstacle penetrating the body at the
//     start of a load step) it is taken and the current pair joins the
//     filter. Where the obstacle is not convex towards the body the
//     linearisation is not conservative and a step decreasing L may
//     penetrate by O(δ²/R): the filter takes it and the next linearisation
//     repairs it, instead of shrinking Δ until the error is below θ_tol;
//  6. Δ doubles after a very successful step that reached the boundary of
//     the region and is halved (to half the step) otherwise or on rejection.
// For convex obstacles (plane, sphere, cylinder: d convex outside) the
// linearisation is conservative, d(y + δ) ≥ d(y) + ∇d·δ, so accepted steps
// from a feasible state stay feasible.
//
// Indefinite Hessians (SVK in compression, neo-Hooke far from the reference
// state; already the hex8 cube compressed to λ = 0.6 has an indefinite
// coarse Galerkin matrix): the model is bounded on the box, and TNNMG only
// needs positive diagonal blocks for its projected Gauss–Seidel steps (each
// one exact minimisation of the model over a node's box) and some SPD
// coarse matrix (its correction is a direction the line search checks:
// zero step where the curvature is not positive). So the coarsest matrix
// is factorised with a diagonal shift where it is indefinite
// (DirectSolverOptions::shift_indefinite) and the fine model stays exact,
// which keeps Newton's quadratic convergence. Only where a diagonal block
// itself is not positive definite is the whole model shifted, ∇²E + σ D
// (D its diagonal, σ = 1e-4, 1e-3, ... 10): a proximal term, which keeps
// the model a model (ρ decides) and shortens the step like a smaller Δ.

// The competitor (outer = newton): the same linearised contact problem
// solved without a trust region and the full step taken, damped only where
// it would invert a cell — the load-stepped (semi-smooth) Newton method of
// finite-deformation contact codes when the inner solver is pdas. Where the
// Hessian is indefinite its model has no minimiser, and Newton reports the
// load step as failed ("indefinite") instead of shifting it.
//
// Each load step starts from the secant extrapolation of the last two
// converged states (LargeDeformationOptions::predictor).
//
// A load step that does not converge within max_outer iterations, or whose
// Δ collapses, is halved and retried (at most max_halvings times); each
// halving is reported in the result.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "contact/boundary_conditions.hh"
#include "contact/deformed_mortar_pairs.hh"
#include "contact/expression.hh"
#include "contact/material.hh"
#include "contact/obstacle.hh"
#include "contact/signorini.hh"
#include "grid/grid_hierarchy.hh"
#include "solver/box_solver.hh"

namespace cmg::contact {

enum class OuterLoop { trust_region, newton };

struct LargeDeformationOptions {
  OuterLoop outer = OuterLoop::trust_region;
  int load_steps = 10;   ///< equal increments of the load parameter t ∈ (0, 1]
  int max_halvings = 6;  ///< halvings of a failed load step before giving up
  int max_outer = 60;    ///< outer iterations per attempted load step
  /// A load step has converged when an accepted step has ‖δ‖_∞ ≤ tolerance ×
  /// max(‖u‖_∞, 1e-6 × the body's extent) at a feasible state.
  double tolerance = 1e-10;
  double initial_radius = 0.0;  ///< Δ₀; 0: a tenth of the body's extent
  double eta = 0.01;            ///< accept when ρ = ared/pred ≥ eta
  std::string inner_solver = "tnnmg";
  solver::BoxSolverOptions inner;
  /// The inner box solver's relative correction tolerance: the relative size
  /// of the last accepted step, between this floor and 1e-3.
  double inner_tolerance = 1e-12;
  int inner_max_iterations = 500;
  /// Start each load step from the secant extrapolation of the last two
  /// converged states (a continuation predictor) instead of the last one.
  bool predictor = true;
  /// The obstacle's curvature in the model (the Hessian of the Lagrangian,
  /// −Σ λ_p ∇²d(y_p)) and ρ and the filter measured on the Lagrangian
  /// E − Σ λ_p d(y_p); false: E's Hessian and E (linear convergence of the
  /// last outer steps against curved obstacles).
  bool obstacle_curvature = true;
  /// With contact pairs: Δ ≤ pair_radius_factor × the mean face size of
  /// their surfaces, the range of the frozen-coupling linearisation
  /// (deformed_mortar_pairs.hh).
  double pair_radius_factor = 1.0;
  /// With contact pairs: the constraint of slave node p along c_p, the
  /// projection's derivative (transfer::MortarCoupling::
  /// constraint_directions()); false: along the frozen slave normal n_p
  /// (deformed_mortar_pairs.hh).
  bool projection_derivative = true;
  /// With contact pairs: the multiplier part of the Hessian of the
  /// Lagrangian, −Σ_p λ_p ∇²g̃_p (DeformedMortarPairs::multiplier_hessian),
  /// in the model (dropped for a step along which it bends the model down,
  /// OuterStepRecord::pair_curvature), and ρ and the filter on the
  /// Lagrangian E − Σ_p μ_p s_p g̃_p; false: E's Hessian and E. Off by
  /// default: it cuts the outer iterations of sliding and curved contacts
  /// (two hemispheres 1883 → 237, ironing 402 → 296), but on the compressed
  /// blocks with the coarse, rim-removed slave it makes the model nearly
  /// singular along the rim's motion, and the load steps crawl or stop short
  /// of the solution (test_contact_deformed_mortar_pairs).
  bool pair_curvature = false;
};

/// One outer iteration.
struct OuterStepRecord {
  int load_step = 0;  ///< 1-based, in the order attempted
  double load = 0.0;  ///< t of the attempted step
  int iteration = 0;
  double radius = 0.0;         ///< Δ of the model
  double shift = 0.0;          ///< σ of the proximal shift (0: none)
  double predicted = 0.0;      ///< pred = −m(δ), the model's decrease
  double rho = 0.0;            ///< ared / pred (0 where pred ≤ 0)
  double energy = 0.0;         ///< E at the trial state
  double infeasibility = 0.0;  ///< θ at the trial state
  double step_norm = 0.0;      ///< ‖δ‖_∞
  int inner_iterations = 0;
  bool inner_converged = false;
  bool accepted = false;
  /// Why rejected ("inverted", "rho", "infeasible", "indefinite"; "inverted
  /// start": the load step's Dirichlet increment inverted a cell before the
  /// first outer iteration, a record with iteration 0), or "restoration", "damped".
  std::string note;
  /// Wall time of the step, and of its parts: the model (energy, gradient,
  /// Hessian), the inner solve (with the rotation into the nodal frames and
  /// the solver's set-up), the obstacle's signed-distance queries.
  double seconds = 0.0, model_seconds = 0.0, inner_seconds = 0.0, obstacle_seconds = 0.0;
  double inner_setup_seconds = 0.0;  ///< of inner_seconds: the box solver's set-up (Galerkin hierarchy)
  /// The model had the pairs' multiplier Hessian (pair_curvature); false
  /// also where it was dropped for bending the model down along its step,
  /// whose inner iterations are then discarded_inner_iterations.
  bool pair_curvature = false;
  int discarded_inner_iterations = 0;
  /// Mortar pairs: the couplings and basis changes re-evaluated at the
  /// trial state (for θ and the next model), and the model's transformation
  /// (TᵀHT, the finest prolongation, the nodal frames).
  double mortar_seconds = 0.0, mortar_transform_seconds = 0.0;
};

struct LoadStepResult {
  double load = 0.0;
  int outer_iterations = 0, inner_iterations = 0, rejected = 0, halvings_before = 0;
  double energy = 0.0, infeasibility = 0.0, radius = 0.0;
  grid::Point contact_force{0, 0, 0};  ///< total force of the obstacle on the body
  int active_nodes = 0;
  /// Per mortar pair (ContactProblem's numbering): the force of the master
  /// body on the slave body, the slave nodes touching (gap closed), and
  /// which they are (mesh nodes); glued pairs: zero and empty.
  std::vector<grid::Point> pair_force;
  std::vector<int> pair_touching;
  std::vector<std::vector<int>> pair_touching_nodes;
  /// What the step noticed and did not stop for: slave nodes that touched
  /// at the last load step and have left the master surface's search
  /// distance (their constraint is gone), with the pair and a place.
  std::vector<std::string> warnings;
};

struct LargeDeformationResult {
  bool converged = false;
  std::string reason;
  std::vector<LoadStepResult> steps;     ///< the completed load steps
  std::vector<OuterStepRecord> history;  ///< every outer iteration, failed attempts included
  solver::Vector u;                      ///< the last converged state (global coordinates)
};

/// The contact of a state with the obstacle: per contact node (nodes[i] is
/// the node of summary.pressure[i], .gap[i], .active[i]) the gap d/|∇d| at
/// the deformed position (< 0: penetration), the pressure from the
/// residual −∇E (the obstacle's reaction over the node's area) and whether
/// the node touches; the total force of the obstacle on the body.
struct ContactState {
  std::vector<int> nodes;
  ContactSummary summary;
};

/// Where the load path stands after a completed load step: everything the
/// loop carries to the next one, so that a run resumed from it repeats the
/// uninterrupted run's arithmetic exactly (a restart).
struct LoadPathState {
  double done = 0.0;                  ///< t of the last converged state
  double increment = 0.0;             ///< the next load increment
  double radius = 0.0;                ///< Δ at the end of the last load step
  solver::Vector u;                   ///< the converged state at t = done
  std::vector<LoadStepResult> steps;  ///< the completed load steps so far
  solver::Vector previous_u;          ///< the converged state before u (empty at the first step)
  double previous_done = 0.0;         ///< its t
};
/// Called after every completed load step (a checkpoint writer, a progress line).
using LoadStepObserver = std::function<void(const LoadPathState&)>;

/// Ownership: the hierarchy is lent (must outlive the problem); the
/// obstacle is shared. Loads (Dirichlet values, tractions, body force) and
/// the obstacle's translation are those at t = 1 and scale linearly with t;
/// a boundary moved rigidly (BoundaryCondition::motion) follows its motion
/// at t instead (pressed in and slid, or rotated to large angles).
class LargeDeformationProblem {
 public:
  /// Throws std::runtime_error for unknown boundary names or invalid materials.
  LargeDeformationProblem(const grid::GridHierarchy& hierarchy, int level,
                          std::map<int, HyperelasticMaterial> materials, std::vector<BoundaryCondition> bcs,
                          const VectorExpression& body_force);
  LargeDeformationProblem(grid::GridHierarchy&&, int, std::map<int, HyperelasticMaterial>,
                          std::vector<BoundaryCondition>, const VectorExpression&) = delete;  // would dangle

  /// Contact of the named boundaries with `obstacle`, moved rigidly with
  /// the load (RigidMotion at t). Nodes farther than search_distance from
  /// the obstacle in the reference state are left out. A body that starts
  /// inside the obstacle is an error (std::runtime_error with the number of
  /// nodes, the deepest depth and its place) unless allowed: then the first
  /// load step restores feasibility before it minimises.
  void set_obstacle(std::shared_ptr<const Obstacle> obstacle, const std::vector<std::string>& boundaries,
                    const RigidMotion& motion = {}, double search_distance = 1e300,
                    bool allow_initial_penetration = false);

  /// Contact (and glued) pairs between bodies of the mesh, on the current
  /// configuration (deformed_mortar_pairs.hh). Bodies that overlap in the
  /// initial configuration (the mortar's weighted gap) by more than 1e-6 ×
  /// the mesh extent are an error (ProblemDataError with the pair, the
  /// depth and the place) unless allowed: then the first load step pushes
  /// them apart. Throws ProblemDataError for unknown surfaces, Dirichlet
  /// data on constrained slave nodes, pairs that cannot be ordered.
  void set_pairs(std::vector<PairOptions> pairs, bool allow_initial_penetration = false);
  const DeformedMortarPairs* pairs() const { return pairs_.get(); }

  /// The load path from t = 0, or from `resume` (a state an observer was
  /// given by a run of the same problem and options). Throws
  /// std::invalid_argument for invalid options or a resume state of another size.
  LargeDeformationResult solve(const LargeDeformationOptions& options = {}, const LoadStepObserver& observer = {},
                               const LoadPathState* resume = nullptr) const;

  const grid::Mesh& mesh() const { return hierarchy_.level(level_); }
  /// E(u) at load t (stored energy − t fᵀu); +∞ with an inverted cell (any model).
  double energy(const solver::Vector& u, double t) const;
  /// The contact at state u and load t (empty without an obstacle). At a
  /// converged state of a load step this is what the step's summary holds.
  ContactState contact_state(const solver::Vector& u, double t) const;
  /// The obstacle's rigid motion (for drawing the moved obstacle).
  const RigidMotion& obstacle_motion() const { return motion_; }

 private:
  bool attempt_load_step(double t, solver::Vector& u, double& radius, const LargeDeformationOptions& options,
                         LargeDeformationResult& result, LoadStepResult& step) const;
  void summarize_pairs(const PairLinearisation& l, const solver::Vector& u, double t,
                       const std::vector<LoadStepResult>& done, LoadStepResult& step) const;
  double infeasibility(const solver::Vector& u, double t) const;
  /// The constraint at the deformed contact nodes: normals n_p = −∇d/|∇d|,
  /// gaps d/|∇d|, |∇d|, and where asked the moved obstacle's ∇²d/|∇d|.
  struct Linearisation {
    std::vector<grid::Point> normals;
    std::vector<double> gaps, gradient_norms;
    std::vector<std::array<double, 9>> curvatures;
  };
  Linearisation linearise_contact(const solver::Vector& u, double t, bool with_curvature) const;
  double distance(const grid::Point& y, double t) const { return obstacle_->distance(motion_.to_reference(y, t)); }
  /// At a converged load step: no node beyond the search distance inside the obstacle (ProblemDataError).
  void check_outside_nodes(const solver::Vector& u, double t, int load_step) const;

  const grid::GridHierarchy& hierarchy_;
  int level_;
  int d_;
  std::map<int, HyperelasticMaterial> materials_;
  solver::DofMask fixed_;
  solver::Vector dirichlet_;  ///< values at t = 1
  /// The value of fixed dof i at load t (t × dirichlet_, or its boundary's motion).
  double dirichlet_value(long i, double t) const;
  std::vector<std::optional<RigidMotion>> motions_;  ///< per boundary condition
  std::vector<int> dirichlet_source_;                ///< per dof: the condition fixing it (−1: none)
  solver::Vector load_;                              ///< f at t = 1 (body force and tractions)
  std::vector<solver::Matrix> prolongations_;
  solver::Matrix pattern_;
  double extent_ = 1.0;
  std::shared_ptr<const Obstacle> obstacle_;
  RigidMotion motion_;
  std::vector<int> contact_nodes_;
  std::vector<double> contact_areas_;
  // The contact boundary's nodes beyond the search distance at t = 0 (and
  // their boundary areas): checked at every converged load step.
  std::vector<int> outside_nodes_;
  double search_distance_ = 1e300;
  std::vector<double> outside_areas_;
  std::shared_ptr<const DeformedMortarPairs> pairs_;
};

}  // namespace cmg::contact
