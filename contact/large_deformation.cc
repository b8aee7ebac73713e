#include "contact/large_deformation.hh"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <utility>

#include "contact/contact_boundary.hh"
#include "contact/contact_problem.hh"
#include "contact/hyperelastic_energy.hh"
#include "contact/signorini.hh"
#include "contact/sparsity.hh"
#include "solver/block_structure.hh"
#include "solver/timer.hh"

namespace cmg::contact {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

grid::Point deformed(const grid::Mesh& mesh, const solver::Vector& u, int node, int d) {
  grid::Point y = mesh.nodes[node];
  for (int i = 0; i < d; ++i) y[i] += u[static_cast<long>(node) * d + i];
  return y;
}

/// The filter of a load step (Fletcher & Leyffer 2002, as used by Youett,
/// Sander & Kornhuber 2019): pairs (θ, E) of infeasibility and energy that
/// a trial state must improve on in one of the two, by a margin. A pair
/// enters after a θ-type (restoration) step, so the loop cannot cycle
/// between lowering E and lowering θ; θ_max bounds how far an
/// energy-decreasing step may penetrate.
class Filter {
 public:
  /// θ below `feasible` counts as 0 (round-off of the distance).
  Filter(double max_infeasibility, double force_scale, double feasible)
      : max_infeasibility_(max_infeasibility), force_scale_(force_scale), feasible_(feasible) {}
  /// (θ, E) improves on every entry and on the current pair (θc, Ec).
  /// The energy margin γ θ_j F (F: the size of the model's forces) makes
  /// the two measures commensurable: γ × the work a penetration θ_j does.
  bool acceptable(double theta, double E, double theta_c, double E_c) const {
    if (!(theta <= max_infeasibility_)) return false;
    if (!improves(theta, E, theta_c, E_c)) return false;
    for (const auto& [tj, ej] : entries_)
      if (!improves(theta, E, tj, ej)) return false;
    return true;
  }
  void add(double theta, double E) { entries_.emplace_back(theta, E); }
  double max_infeasibility() const { return max_infeasibility_; }
  double force_scale() const { return force_scale_; }

 private:
  static constexpr double gamma_ = 1e-5;
  bool improves(double theta, double E, double tj, double ej) const {
    if (theta <= feasible_) theta = 0.0;
    if (tj <= feasible_) tj = 0.0;
    return theta <= (1.0 - gamma_) * tj || E <= ej - gamma_ * tj * force_scale_;
  }
  double max_infeasibility_, force_scale_, feasible_;
  std::vector<std::pair<double, double>> entries_;
};

}  // namespace

LargeDeformationProblem::LargeDeformationProblem(const grid::GridHierarchy& hierarchy, int level,
                                                 std::map<int, HyperelasticMaterial> materials,
                                                 std::vector<BoundaryCondition> bcs, const VectorExpression& body_force)
    : hierarchy_(hierarchy), level_(level), materials_(std::move(materials)) {
  if (level < 0 || level >= hierarchy.n_levels())
    throw std::invalid_argument(
        fmt::format("LargeDeformationProblem: level {} of a hierarchy of {} levels", level, hierarchy.n_levels()));
  const grid::Mesh& m = mesh();
  d_ = m.dim;
  if (m.cell_type != grid::CellType::tri3 && m.cell_type != grid::CellType::tet4 &&
      m.cell_type != grid::CellType::quad4 && m.cell_type != grid::CellType::hex8)
    throw std::runtime_error("LargeDeformationProblem: unsupported cell type");
  // Validates the materials and the ids of the cells at the reference state.
  hyperelastic_energy(m, materials_, solver::Vector::Zero(static_cast<long>(m.n_nodes()) * d_));
  DirichletData dd = dirichlet_data(m, bcs, d_);
  fixed_.swap(dd.fixed);
  dirichlet_.swap(dd.values);
  for (const BoundaryCondition& bc : bcs) motions_.push_back(bc.motion);
  dirichlet_source_.swap(dd.source);
  load_ = solver::Vector::Zero(static_cast<long>(m.n_nodes()) * d_);
  add_volume_load(m, body_force, d_, load_);
  add_neumann_load(m, bcs, d_, load_);
  prolongations_.resize(level);
  for (int k = 1; k <= level; ++k) {
    solver::Matrix P = solver::expand_blocks(hierarchy.prolongation(k), d_);
    prolongations_[k - 1].swap(P);
  }
  solver::Matrix pattern = stiffness_pattern(m, d_);
  pattern_.swap(pattern);
  double lo[3] = {kInf, kInf, kInf}, hi[3] = {-kInf, -kInf, -kInf};
  for (const auto& p : m.nodes)
    for (int i = 0; i < 3; ++i) lo[i] = std::min(lo[i], p[i]), hi[i] = std::max(hi[i], p[i]);
  extent_ = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2], 1e-300});
}

void LargeDeformationProblem::set_obstacle(std::shared_ptr<const Obstacle> obstacle,
                                           const std::vector<std::string>& boundaries, const RigidMotion& motion,
                                           double search_distance, bool allow_initial_penetration) {
  if (!obstacle) throw std::invalid_argument("LargeDeformationProblem::set_obstacle: no obstacle");
  motion.check_path();
  obstacle_ = std::move(obstacle);
  motion_ = motion;
  search_distance_ = search_distance;
  const BoundaryNodes bn = boundary_nodes(mesh(), boundaries);
  contact_nodes_.clear();
  contact_areas_.clear();
  outside_nodes_.clear();
  outside_areas_.clear();
  int penetrating = 0, deepest = -1;
  double depth = 0.0;
  for (std::size_t i = 0; i < bn.nodes.size(); ++i) {
    const double dist = distance(mesh().nodes[bn.nodes[i]], 0.0);
    if (std::abs(dist) > search_distance) {
      outside_nodes_.push_back(bn.nodes[i]);
      outside_areas_.push_back(bn.area[i]);
      continue;
    }
    contact_nodes_.push_back(bn.nodes[i]);
    contact_areas_.push_back(bn.area[i]);
    if (dist < -1e-12 * extent_) {
      ++penetrating;
      if (-dist > depth) depth = -dist, deepest = bn.nodes[i];
    }
  }
  if (penetrating > 0 && !allow_initial_penetration) {
    const grid::Point& x = mesh().nodes[deepest];
    throw std::runtime_error(fmt::format(
        "the obstacle ({}) penetrates the body in the initial configuration at {} nodes of the contact boundary, "
        "deepest by {:.6g} at node {} ({:.6g}, {:.6g}, {:.6g}); move the obstacle or set "
        "obstacle.allow_initial_penetration = true",
        obstacle_->describe(), penetrating, depth, deepest, x[0], x[1], x[2]));
  }
}

// The nodes beyond the search distance at t = 0 carry no constraint, so a
// search distance shorter than the obstacle's approach (or the body's
// motion towards it) lets them pass into it silently (the indentation with
// search_distance = 0.01: force 0.036 against 0.082, exit 0). At every
// converged load step they are measured against the obstacle at t
// (contact::missed_obstacle_nodes, as after a linear solve).
void LargeDeformationProblem::check_outside_nodes(const solver::Vector& u, double t, int load_step) const {
  const MissedObstacleNodes missed = missed_obstacle_nodes(
      outside_nodes_, outside_areas_, mesh().dim,
      [&](int p) { return obstacle_penetration(*obstacle_, motion_.to_reference(deformed(mesh(), u, p, d_), t), d_); },
      extent_);
  if (missed.count == 0) return;
  throw ProblemDataError(
      ProblemPart::obstacle, -1, "contact with the obstacle",
      fmt::format("load step {} (t = {:g}): {}", load_step, t,
                  missed_obstacle_nodes_message(missed.count, missed.depth, missed.face_size, missed.node,
                                                mesh().nodes[missed.node], search_distance_)));
}

void LargeDeformationProblem::set_pairs(std::vector<PairOptions> pairs, bool allow_initial_penetration) {
  auto p = std::make_shared<const DeformedMortarPairs>(hierarchy_, level_, std::move(pairs), fixed_);
  const PairLinearisation l = p->linearise(solver::Vector::Zero(static_cast<long>(mesh().n_nodes()) * d_));
  // A contact pair that does not meet in the reference configuration would
  // constrain nothing until its surfaces come within the search distance,
  // which the contact search measures from the slave: bodies could pass
  // through each other unnoticed on the way.
  for (std::size_t e = 0; e < l.order.size(); ++e) {
    const int k = l.order[e];
    const PairOptions& pair = p->pairs()[k];
    try {
      check_pair_meets(pair, l.overlap_areas[e], " in the initial configuration");
    } catch (const std::exception& e) {
      throw ProblemDataError(ProblemPart::pair, k, p->pair_name(k), e.what());
    }
  }
  if (l.infeasibility > 1e-6 * extent_ && !allow_initial_penetration) {
    const grid::Point& x = mesh().nodes[l.deepest_node];
    throw ProblemDataError(
        ProblemPart::pair, l.deepest_pair, p->pair_name(l.deepest_pair),
        fmt::format("the bodies overlap in the initial configuration by up to {:.6g} (the weighted gap along the "
                    "slave normal), deepest at slave node {} ({:.6g}, {:.6g}, {:.6g}); move them apart or allow the "
                    "initial penetration (the first load step then pushes them apart)",
                    l.infeasibility, l.deepest_node, x[0], x[1], x[2]));
  }
  pairs_ = std::move(p);
}

// The pairs at a converged state: forces, touching nodes, and the touching
// nodes of the last load step that no longer carry a constraint (a slave
// surface that slid off the master or out of the search distance).
void LargeDeformationProblem::summarize_pairs(const PairLinearisation& l, const solver::Vector& u, double t,
                                              const std::vector<LoadStepResult>& done, LoadStepResult& step) const {
  const double touch = 1e-9 * extent_;
  solver::Vector r = solver::Vector::Zero(u.size());
  add_hyperelastic_gradient(mesh(), materials_, u, r);
  r = t * load_ - r;
  pairs_->pair_forces(l, r, touch, step.pair_force, step.pair_touching);
  const std::size_t n_pairs = pairs_->pairs().size();
  step.pair_touching_nodes.assign(n_pairs, {});
  std::vector<std::vector<int>> constrained(n_pairs);
  for (std::size_t e = 0; e < l.constraints.size(); ++e) {
    const int k = l.order[e];
    for (const ContactNode& c : l.constraints[e].nodes()) {
      constrained[k].push_back(c.node);
      if (!pairs_->pairs()[k].glued && c.gap <= touch) step.pair_touching_nodes[k].push_back(c.node);
    }
    std::sort(constrained[k].begin(), constrained[k].end());
  }
  if (done.empty() || done.back().pair_touching_nodes.size() != n_pairs) return;
  for (std::size_t k = 0; k < n_pairs; ++k) {
    int lost = 0, first = -1;
    for (int p : done.back().pair_touching_nodes[k])
      if (!std::binary_search(constrained[k].begin(), constrained[k].end(), p)) {
        if (lost++ == 0) first = p;
      }
    if (lost == 0) continue;
    const grid::Point y = deformed(mesh(), u, first, d_);
    step.warnings.push_back(fmt::format(
        "{}: {} slave node(s) that touched the master at t = {:g} have left its search distance (or slid off "
        "it) at t = {:g} and carry no constraint now, e.g. node {} at ({:.6g}, {:.6g}, {:.6g}); raise the pair's "
        "search distance if they should still be in contact",
        pairs_->pair_name(static_cast<int>(k)), lost, done.back().load, t, first, y[0], y[1], y[2]));
  }
}

double LargeDeformationProblem::energy(const solver::Vector& u, double t) const {
  // An inverted cell makes the state inadmissible for every model (SVK's
  // W stays finite there, but such a state is no deformation): +∞, so that
  // no step to it is ever accepted.
  const HyperelasticEvaluation e = hyperelastic_energy(mesh(), materials_, u);
  return e.inverted_cell >= 0 ? kInf : e.energy - t * load_.dot(u);
}

double LargeDeformationProblem::infeasibility(const solver::Vector& u, double t) const {
  double theta = 0.0;
  if (!obstacle_) return theta;
  for (int p : contact_nodes_) theta = std::max(theta, -distance(deformed(mesh(), u, p, d_), t));
  return theta;
}

LargeDeformationProblem::Linearisation LargeDeformationProblem::linearise_contact(const solver::Vector& u, double t,
                                                                                  bool with_curvature) const {
  Linearisation l;
  // The moved obstacle's Hessian R ∇²d(x) Rᵀ = Σ_ij ∇²d_ij (R e_i)(R e_j)ᵀ.
  std::array<grid::Point, 3> axes;
  for (int i = 0; i < 3; ++i) {
    grid::Point e{0, 0, 0};
    e[i] = 1.0;
    axes[i] = motion_.rotate(e, t);
  }
  for (int p : contact_nodes_) {
    const grid::Point y = deformed(mesh(), u, p, d_);
    const grid::Point x = motion_.to_reference(y, t);
    const double dist = obstacle_->distance(x);
    const grid::Point grad = motion_.rotate(obstacle_->gradient(x), t);
    const double norm = std::sqrt(grad[0] * grad[0] + grad[1] * grad[1] + grad[2] * grad[2]);
    if (!(norm > 0.0) || !std::isfinite(norm) || !std::isfinite(dist))
      throw std::runtime_error(
          fmt::format("large deformation: the obstacle's distance has no gradient at the "
                      "deformed position ({:g}, {:g}, {:g}) of node {}",
                      y[0], y[1], y[2], p));
    l.normals.push_back({-grad[0] / norm, -grad[1] / norm, -grad[2] / norm});
    l.gaps.push_back(dist / norm);
    l.gradient_norms.push_back(norm);
    if (!with_curvature) continue;
    const std::array<double, 9> h = obstacle_->hessian(x);
    std::array<double, 9> moved{};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int a = 0; a < 3; ++a)
          for (int c = 0; c < 3; ++c) moved[3 * a + c] += h[3 * i + j] * axes[i][a] * axes[j][c] / norm;
    l.curvatures.push_back(moved);
  }
  return l;
}

ContactState LargeDeformationProblem::contact_state(const solver::Vector& u, double t) const {
  ContactState s;
  if (!obstacle_) return s;
  const grid::Mesh& m = mesh();
  const long n = u.size();
  const Linearisation l = linearise_contact(u, t, false);
  const SignoriniContact contact(m.n_nodes(), contact_nodes_, l.normals, l.gaps, contact_areas_, fixed_, d_);
  // The reaction of the obstacle: the residual −∇E at the state, in the nodal frames.
  solver::Vector r = solver::Vector::Zero(n);
  add_hyperelastic_gradient(m, materials_, u, r);
  r = t * load_ - r;
  for (long i = 0; i < n; ++i)
    if (fixed_[i]) r[i] = 0.0;
  contact.to_local(r);
  s.nodes = contact_nodes_;
  s.summary = summarize_contact(contact, m, solver::Vector::Zero(n), r, 1e-9 * extent_);
  return s;
}

double LargeDeformationProblem::dirichlet_value(long i, double t) const {
  const int s = dirichlet_source_[i];
  if (s < 0 || !motions_[s]) return t * dirichlet_[i];
  return rigid_displacement(*motions_[s], mesh().nodes[i / d_], t, static_cast<int>(i % d_));
}

bool LargeDeformationProblem::attempt_load_step(double t, solver::Vector& u, double& radius,
                                                const LargeDeformationOptions& o, LargeDeformationResult& result,
                                                LoadStepResult& step) const {
  const grid::Mesh& m = mesh();
  const long n = u.size();
  const int attempt = static_cast<int>(result.steps.size()) + step.halvings_before + 1;
  for (long i = 0; i < n; ++i)
    if (fixed_[i]) u[i] = dirichlet_value(i, t);
  const double theta_tol = 1e-10 * extent_;
  const solver::Vector zero = solver::Vector::Zero(n);
  const bool newton = o.outer == OuterLoop::newton;
  // Inexact inner solves (inexact Newton): the inner tolerance follows the
  // relative size of the last accepted step, so that far from the solution
  // a rough model minimiser suffices and near it the inner error stays
  // O(‖δ‖²), which keeps the outer convergence quadratic.
  double last_relative_step = 1.0;
  // E and θ at u, carried from the accepted trial to the next step.
  double E = energy(u, t);
  // The Dirichlet increment inverted a cell: a failed attempt, in the
  // history so that the halving that follows has its reason.
  if (!std::isfinite(E)) {
    OuterStepRecord rec;
    rec.load_step = attempt;
    rec.load = t;
    rec.energy = E;
    rec.note = "inverted start";
    result.history.push_back(rec);
    return false;
  }
  double theta = infeasibility(u, t);
  // The mortar pairs at u: the coupling of the model's constraint, and θ.
  std::optional<PairLinearisation> pairs_at_u;
  if (pairs_) {
    pairs_at_u = pairs_->linearise(u, o.projection_derivative, o.pair_curvature);
    theta = std::max(theta, pairs_at_u->infeasibility);
  }
  // Δ within the range of the frozen-coupling linearisation of the pairs.
  const double max_radius = pairs_ ? std::min(extent_, o.pair_radius_factor * pairs_->face_size()) : extent_;
  radius = std::min(radius, max_radius);
  // θ_max: the start's infeasibility (a moving obstacle may penetrate it)
  // or a thousandth of the body, whichever is larger.
  std::optional<Filter> filter;
  std::vector<char> qp_active(contact_nodes_.size(), 0);  // contact nodes at their bound in the last model
  std::vector<char> pair_active(m.n_nodes(), 0);          // constrained slave nodes (mesh) at their bound in it
  for (int it = 1; it <= o.max_outer; ++it) {
    const auto t_step = solver::Clock::now();
    double t_obstacle = 0.0;  // signed-distance queries of this step
    // The model at u: gradient and Hessian of E, Dirichlet dofs eliminated.
    solver::Vector g = solver::Vector::Zero(n);
    solver::Matrix H = pattern_;
    add_hyperelastic_gradient_and_hessian(m, materials_, u, g, H);
    g -= t * load_;
    for (long i = 0; i < n; ++i)
      if (fixed_[i]) g[i] = 0.0;
    // The constraint linearised at the deformed contact nodes.
    auto t0 = solver::Clock::now();
    const Linearisation lin = linearise_contact(u, t, o.obstacle_curvature);
    const std::vector<grid::Point>& normals = lin.normals;
    const std::vector<double>& gaps = lin.gaps;
    t_obstacle += solver::seconds_since(t0);
    // The Hessian of the Lagrangian L = E − Σ λ_p d(y_p): the multiplier
    // estimates λ_p ≥ 0 from the residual at the touching nodes (the
    // obstacle's reaction along its normal: at a solution exactly the
    // multiplier), and the obstacle's curvature −λ_p ∇²d(y_p) in the node's
    // diagonal block. Without it the model misses how the contact force
    // turns as a node slides over a curved obstacle, and the last outer
    // steps converge linearly instead of quadratically.
    std::vector<double> lambda(contact_nodes_.size(), 0.0);
    if (o.obstacle_curvature) {
      for (std::size_t i = 0; i < contact_nodes_.size(); ++i) {
        // Touching: in the last model's active set (a node that slid along
        // the tangent plane has lifted off by O(δ²) but carries the
        // reaction) or on the obstacle now.
        if (!qp_active[i] && gaps[i] > 1e-8 * extent_) continue;
        const long p = contact_nodes_[i];
        double r = 0.0;
        for (int k = 0; k < d_; ++k) r -= g[p * d_ + k] * normals[i][k];
        lambda[i] = std::max(r, 0.0);
        if (lambda[i] == 0.0) continue;
        for (int a = 0; a < d_; ++a)
          for (int c = 0; c < d_; ++c)
            if (!fixed_[p * d_ + a] && !fixed_[p * d_ + c] && lin.curvatures[i][3 * a + c] != 0.0)
              H.coeffRef(p * d_ + a, p * d_ + c) -= lambda[i] * lin.curvatures[i][3 * a + c];
      }
    }
    // The Lagrangian's multiplier term at u (−Σ λ_p d_p, d_p = gaps).
    double multiplier_term = 0.0;
    for (std::size_t i = 0; i < lambda.size(); ++i) multiplier_term -= lambda[i] * gaps[i];
    // The same for the pairs: −Σ μ_p h_p with h_p = s_p g̃_p the bound of
    // the constraint ĉ_p·δ̃_p ≤ h_p, and the Hessian term −Σ λ_p ∇²g̃_p.
    std::vector<std::vector<double>> pair_mu;
    solver::Matrix pair_hessian;  // in the pairs' coordinates, added after their transform
    if (pairs_ && o.pair_curvature) {
      const solver::Matrix K = pairs_->multiplier_hessian(*pairs_at_u, -g, pair_active, 1e-8 * extent_, pair_mu);
      if (K.nonZeros() > 0) pair_hessian = pairs_->transform_multiplier_hessian(*pairs_at_u, K, pair_mu, fixed_);
      for (std::size_t e = 0; e < pair_mu.size(); ++e)
        for (std::size_t i = 0; i < pair_mu[e].size(); ++i)
          multiplier_term -= pair_mu[e][i] * pairs_at_u->constraints[e].nodes()[i].gap;
    }
    const double L = E + multiplier_term;
    solver::Vector b = -g;
    apply_dirichlet(H, b, fixed_, zero);
    if (!filter)
      filter.emplace(std::max(theta, 1e-3 * extent_), std::max(b.lpNorm<Eigen::Infinity>(), 1e-300), theta_tol);
    const double t_model = solver::seconds_since(t_step) - t_obstacle;
    const auto t_inner = solver::Clock::now();
    const SignoriniContact contact(m.n_nodes(), contact_nodes_, normals, gaps, contact_areas_, fixed_, d_);
    // The pairs' basis changes and frames first, then the obstacle's frames
    // (the order of ContactProblem; obstacle and slave nodes are disjoint).
    const std::vector<solver::Matrix>& P0 = pairs_ ? pairs_->prolongations() : prolongations_;
    solver::Matrix finest = P0.empty() ? solver::Matrix() : P0.back();
    OuterStepRecord rec;
    if (pairs_) {
      const auto t_pairs = solver::Clock::now();
      pairs_->transform(*pairs_at_u, H, b, P0.empty() ? nullptr : &finest);
      rec.mortar_transform_seconds = solver::seconds_since(t_pairs);
    }
    contact.rotate_system(H, b);
    // The model with the pairs' multiplier Hessian, if there is one.
    solver::Matrix H_curved;
    if (pair_hessian.nonZeros() > 0) {
      solver::Vector unused = solver::Vector::Zero(n);
      contact.rotate_system(pair_hessian, unused);
      H_curved = H + pair_hessian;
    }
    std::vector<solver::Matrix> P(P0.size());
    for (std::size_t k = 0; k < P.size(); ++k) {
      solver::Matrix copy = k + 1 == P.size() ? contact.rotate_prolongation(finest) : P0[k];
      P[k].swap(copy);
    }
    solver::Vector lo, hi;
    contact.bounds(fixed_, zero, lo, hi);
    solver::DofMask equality(n, 0);  // glued ties: exact equalities, outside the trust region
    if (pairs_) pairs_->add_bounds(*pairs_at_u, u, lo, hi, equality);
    const solver::Vector constraint_hi = hi;    // before the trust region
    const double box = newton ? kInf : radius;  // Newton: the linearised constraint alone
    for (long i = 0; i < n; ++i) {
      if (fixed_[i] || equality[i]) continue;
      lo[i] = std::max(lo[i], -box);
      hi[i] = std::min(hi[i], box);
      if (hi[i] < lo[i]) lo[i] = hi[i] = (hi[i] < -box ? -box : box);  // deeper than Δ: move by Δ
    }
    // The inner solve, with a proximal shift where the model is not convex enough to set it up.
    rec.load_step = attempt;
    rec.load = t;
    rec.iteration = it;
    rec.radius = newton ? kInf : radius;
    solver::Vector delta = solver::Vector::Zero(n);
    solver::BoxSolveResult inner;
    double pred = 0.0;  // −m(δ) of the model that was solved
    // First the model with the pairs' multiplier Hessian; if that turns out
    // to bend the model down along its own step (δᵀKδ < −½ δᵀ∇²E δ: the
    // pressure terms outweigh half the elastic stiffness there, and the
    // model runs to the trust region's edge along a direction the true
    // Lagrangian does not have — measured on the compressed blocks at
    // λ = 0.7, where the first-order constraint error and the segments'
    // motion are not in K), the same model without it.
    const bool curved = H_curved.nonZeros() > 0;
    for (int model = curved ? 0 : 1; model < 2; ++model) {
      const solver::Matrix& Hm = model == 0 ? H_curved : H;
      const solver::Vector diag = Hm.diagonal();
      solver::Matrix shifted;   // H + σ|D|, only once a shift is needed
      std::string setup_error;  // why the last shift was not enough
      for (double shift = 0.0;; shift = shift == 0.0 ? 1e-4 : 10.0 * shift) {
        if (shift > 10.0)
          throw std::runtime_error(fmt::format(
              "large deformation: the model at load {:g} is not convex enough for the inner solver even with a "
              "proximal shift of 10 x its diagonal ({})",
              t, setup_error));
        if (shift > 0.0) {
          shifted = Hm;
          for (long i = 0; i < n; ++i)
            if (!fixed_[i]) shifted.coeffRef(i, i) += shift * std::abs(diag[i]);
        }
        const solver::Matrix& Hs = shift > 0.0 ? shifted : Hm;
        try {
          const solver::BoxConstrainedProblem qp(Hs, b, lo, hi, d_);
          solver::BoxSolverOptions io = o.inner;
          io.tnnmg.linear.coarse_solver.shift_indefinite = true;
          // An indefinite coarsest matrix has a shifted factor, which CG with
          // that factor cannot use (it needs A_0 positive definite); and each
          // model is solved afresh, so the factor is new anyway.
          io.tnnmg.coarse_cg_steps = 0;
          io.pdas.linear.coarse_solver.shift_indefinite = true;
          io.pdas.relative_to_initial = true;  // the tolerance below is a relative reduction, as TNNMG's
          auto box = solver::make_box_solver(o.inner_solver, qp, P, io);
          solver::BoxLoopOptions bo;
          bo.loop.tolerance = std::clamp(last_relative_step, o.inner_tolerance, std::max(o.inner_tolerance, 1e-3));
          bo.loop.max_iterations = o.inner_max_iterations;
          delta.setZero();
          rec.inner_setup_seconds += box->setup_seconds();
          inner = box->solve(delta, bo);
          rec.shift = shift;
          pred = b.dot(delta) - 0.5 * delta.dot(Hs * delta);
          break;
        } catch (const std::runtime_error& e) {
          setup_error = e.what();
          if (!newton) continue;    // a diagonal block not positive definite: shift further
          rec.note = "indefinite";  // Newton's model has no minimiser: the load step fails
          rec.accepted = false;
          result.history.push_back(rec);
          ++step.outer_iterations;
          return false;
        }
      }
      if (model == 0) {
        const double bend = delta.dot(pair_hessian * delta), stiff = delta.dot(H * delta);
        if (!(bend < -0.5 * stiff)) {
          rec.pair_curvature = true;
          break;
        }
        rec.discarded_inner_iterations = inner.iterations;
      }
    }
    for (std::size_t i = 0; i < contact_nodes_.size(); ++i) {
      qp_active[i] = 0;
      for (int k = 0; k < d_; ++k) {
        const long j = static_cast<long>(contact_nodes_[i]) * d_ + k;
        if (!fixed_[j] && std::isfinite(constraint_hi[j]) &&
            delta[j] >= constraint_hi[j] - 1e-12 * std::max(1.0, std::abs(constraint_hi[j])))
          qp_active[i] = 1;
      }
    }
    // The pairs' constrained nodes at their bound in this model, and the
    // multiplier term's linear part −Σ μ_p ĉ_p·δ̃_p (δ in the pairs' frames:
    // the constrained component, with its sign, is ĉ_p·δ̃_p).
    if (pairs_) {
      solver::Vector local = delta;
      contact.to_global(local);  // the obstacle's frames off: the pairs' coordinates remain
      std::fill(pair_active.begin(), pair_active.end(), 0);
      for (std::size_t e = 0; e < pairs_at_u->constraints.size(); ++e) {
        const SignoriniContact& pc = pairs_at_u->constraints[e];
        if (pc.glued()) continue;
        for (std::size_t i = 0; i < pc.nodes().size(); ++i) {
          const ContactNode& c = pc.nodes()[i];
          const double cv = c.sign * local[static_cast<long>(d_) * c.node + c.component];
          if (cv >= c.gap - 1e-12 * std::max(1.0, std::abs(c.gap))) pair_active[c.node] = 1;
          if (!pair_mu.empty()) pred -= pair_mu[e][i] * cv;
        }
      }
    }
    rec.inner_seconds = solver::seconds_since(t_inner);
    rec.model_seconds = t_model;
    rec.inner_iterations = inner.iterations;
    rec.inner_converged = inner.converged;
    step.inner_iterations += inner.iterations;
    contact.to_global(delta);
    if (pairs_) pairs_->to_global(*pairs_at_u, delta);
    solver::Vector trial = u + delta;
    double E_trial = energy(trial, t);
    if (newton && !std::isfinite(E_trial)) {
      // Newton's only damping: halve the step until no cell is inverted.
      for (int k = 0; k < 40 && !std::isfinite(E_trial); ++k) {
        delta *= 0.5;
        trial = u + delta;
        E_trial = energy(trial, t);
      }
      rec.note = "damped";
    }
    t0 = solver::Clock::now();
    // θ at the trial; the Lagrangian there, and the model's decrease of it:
    // pred (of the quadratic model) − Σ λ_p n_p·δ_p, the multiplier term's
    // linear part (n_p = −∇d/|∇d|). For λ = 0 both are E's. One distance
    // query per contact node.
    double theta_trial = 0.0, L_trial = E_trial;
    for (std::size_t i = 0; i < contact_nodes_.size(); ++i) {
      const int p = contact_nodes_[i];
      const double dist = distance(deformed(m, trial, p, d_), t);
      theta_trial = std::max(theta_trial, -dist);
      if (lambda[i] == 0.0) continue;
      double nd = 0.0;
      for (int k = 0; k < d_; ++k) nd += normals[i][k] * delta[static_cast<long>(p) * d_ + k];
      pred -= lambda[i] * nd;
      L_trial -= lambda[i] * dist / lin.gradient_norms[i];
    }
    t_obstacle += solver::seconds_since(t0);
    // The pairs re-evaluated at the trial (not at an inverted one): θ of the
    // current surfaces, and the next model's coupling if the trial is taken.
    std::optional<PairLinearisation> pairs_at_trial;
    if (pairs_ && std::isfinite(E_trial)) {
      pairs_at_trial = pairs_->linearise(trial, o.projection_derivative, o.pair_curvature);
      theta_trial = std::max(theta_trial, pairs_at_trial->infeasibility);
      rec.mortar_seconds = pairs_at_trial->seconds;
      // −Σ μ_p h_p at the trial: its bounds are s_p g̃_p there (by mesh node;
      // a node that lost its multiplier has left the master: h_p > 0, not
      // measured, left out).
      std::vector<double> trial_gap;
      for (std::size_t e = 0; e < pair_mu.size(); ++e) {
        trial_gap.assign(m.n_nodes(), 0.0);
        for (const ContactNode& c : pairs_at_trial->constraints[e].nodes()) trial_gap[c.node] = c.gap;
        const auto& at_u = pairs_at_u->constraints[e].nodes();
        for (std::size_t i = 0; i < at_u.size(); ++i) L_trial -= pair_mu[e][i] * trial_gap[at_u[i].node];
      }
    }
    const double step_norm = delta.lpNorm<Eigen::Infinity>();
    const double scale = std::max(u.lpNorm<Eigen::Infinity>(), 1e-6 * extent_);
    // At convergence the predicted decrease drops below the round-off of E
    // and ρ means nothing: such a step is taken (it is a Newton step whose
    // size is below any change E can show) and ends the load step. E's
    // round-off is far above ε|E|: in each cell W is a small difference of
    // O(strain) terms (neo-Hooke: ½μ(tr C − 3) − μ ln J), so 1e-11 |E|.
    // The energy-norm size of such a step is about √(1e-11) of the state's,
    // and the error after taking it is of its square.
    // (Not for a shifted model: its steps converge linearly, and a step at
    // the round-off of E can still be far from the tolerance.)
    const bool below_round_off = std::abs(pred) <= 1e-11 * std::max(std::abs(E), 1e-300);
    const bool round_off = rec.shift == 0.0 && below_round_off;
    // A step cut short by the trust region is no Newton step, however small
    // the region has become (after rejections): it does not end the load
    // step (it used to, and a collapsed region then stopped far from the
    // solution; found with a nonconvex model).
    const bool at_edge = !newton && step_norm >= 0.99 * radius;
    const bool small = (step_norm <= o.tolerance * scale || round_off) && !at_edge;
    rec.energy = E_trial;
    rec.infeasibility = theta_trial;
    rec.step_norm = step_norm;
    rec.predicted = pred;
    rec.rho = pred > 0.0 ? (L - L_trial) / pred : 0.0;
    bool accepted = false;
    if (newton) {
      // Full steps; a trial penetrating a curved obstacle is corrected by the next linearisation.
      accepted = std::isfinite(E_trial);
      if (!accepted) rec.note = "inverted";
    } else if (!std::isfinite(E_trial)) {
      rec.note = "inverted";
    } else if (small && theta_trial <= theta_tol) {
      accepted = true;  // the converging step: its ρ and energy change are round-off
      if (theta > theta_tol) rec.note = "restoration";
    } else if (!filter->acceptable(theta_trial, L_trial, theta, L)) {
      rec.note = theta_trial > filter->max_infeasibility() ? "infeasible" : "filter";
    } else if (pred > 0.0 && (theta <= theta_tol || pred >= filter->force_scale() * theta)) {
      // f-type: the model's decrease outweighs the current infeasibility
      // (at the force level of the model), so the energy decides: ρ.
      // Below E's round-off ρ is noise: a shifted model's step (whose
      // iteration converges linearly, so it does not end the load step) is
      // taken on the model's word. It used to be rejected, the region
      // collapsed, and the load step failed 1e-9 from the solution
      // (compression_neo_hooke with inner mmg at t = 0.76: 14 rejections in a row).
      accepted = rec.rho >= o.eta || (below_round_off && pred > 0.0);
      if (!accepted) rec.note = "rho";
      if (accepted && rec.rho < o.eta) rec.note = "round-off";
    } else {
      // θ-type (restoration; also a model without decrease, whose step the
      // linearised constraint forces): feasibility improves acceptably; the
      // current pair joins the filter, so the energy cannot climb back to it.
      accepted = true;
      rec.note = "restoration";
      filter->add(theta, L);
    }
    rec.accepted = accepted;
    rec.obstacle_seconds = t_obstacle;
    rec.seconds = solver::seconds_since(t_step);
    result.history.push_back(rec);
    ++step.outer_iterations;
    if (accepted) {
      u = trial;
      E = E_trial;
      theta = theta_trial;
      if (pairs_at_trial) pairs_at_u = std::move(pairs_at_trial);
      last_relative_step = step_norm / scale;
      if (rec.note != "restoration" && rec.rho > 0.75 && step_norm >= 0.8 * radius)
        radius = std::min(2.0 * radius, max_radius);
      else if (rec.note != "restoration" && rec.note != "round-off" && rec.rho < 0.25 && !small)
        radius = std::max(0.5 * step_norm, 1e-3 * radius);
      if (small && theta_trial <= theta_tol) {
        // Converged: the contact force from the residual −∇E at the final state.
        const ContactSummary s = contact_state(u, t).summary;
        step.load = t;
        step.energy = E;
        step.infeasibility = theta_trial;
        step.radius = radius;
        step.contact_force = s.total_force;
        step.active_nodes = s.n_active;
        if (pairs_) summarize_pairs(*pairs_at_u, u, t, result.steps, step);
        check_outside_nodes(u, t, static_cast<int>(result.steps.size()) + 1);
        return true;
      }
    } else {
      ++step.rejected;
      radius = 0.5 * (step_norm > 0.0 ? std::min(radius, step_norm) : radius);
      if (radius < 1e-13 * extent_) return false;
    }
  }
  return false;
}

LargeDeformationResult LargeDeformationProblem::solve(const LargeDeformationOptions& o,
                                                      const LoadStepObserver& observer,
                                                      const LoadPathState* resume) const {
  if (o.load_steps < 1 || o.max_outer < 1 || o.max_halvings < 0 || !(o.tolerance > 0.0))
    throw std::invalid_argument(
        fmt::format("LargeDeformationProblem::solve: load_steps {} and max_outer {} must be >= 1, max_halvings {} "
                    ">= 0, tolerance {:g} > 0",
                    o.load_steps, o.max_outer, o.max_halvings, o.tolerance));
  if (pairs_ && obstacle_)  // one frame per node: a slave node's constraint is its pair's
    for (std::size_t k = 0; k < pairs_->pairs().size(); ++k)
      for (int p : contact_nodes_)
        if (!pairs_->pairs()[k].glued &&
            std::binary_search(pairs_->slave_nodes(k).begin(), pairs_->slave_nodes(k).end(), p))
          throw ProblemDataError(ProblemPart::pair, static_cast<int>(k), pairs_->pair_name(static_cast<int>(k)),
                                 fmt::format("slave node {} is also on the obstacle's contact boundary; a node can "
                                             "carry one contact constraint only",
                                             p));
  LargeDeformationResult result;
  const long n = static_cast<long>(mesh().n_nodes()) * d_;
  solver::Vector u = solver::Vector::Zero(n);
  double radius = o.initial_radius > 0.0 ? o.initial_radius : 0.1 * extent_;
  const double full = 1.0 / o.load_steps;
  double done = 0.0, increment = full;
  if (resume) {
    if (resume->u.size() != n || !(resume->done >= 0.0 && resume->done <= 1.0) || !(resume->increment > 0.0) ||
        !(resume->radius > 0.0))
      throw std::invalid_argument(
          fmt::format("LargeDeformationProblem::solve: the resume state (t = {:g}, {} values) does not belong to this "
                      "problem ({} dofs)",
                      resume->done, resume->u.size(), n));
    if (resume->previous_u.size() != 0 && resume->previous_u.size() != n)
      throw std::invalid_argument(
          "LargeDeformationProblem::solve: the resume state's previous state has the wrong size");
    u = resume->u;
    done = resume->done;
    increment = resume->increment;
    radius = resume->radius;
    result.steps = resume->steps;
  }
  // The converged state before u (for the secant predictor).
  solver::Vector u_prev = resume ? resume->previous_u : solver::Vector();
  double t_prev = resume ? resume->previous_done : 0.0;
  int halvings = 0;
  while (done < 1.0 - 1e-14) {
    const double t = std::min(1.0, done + increment);
    // The start of the load step: the secant through the last two converged
    // states extrapolated to t (a continuation predictor; it saves the outer
    // iterations that would follow the moving obstacle and the Dirichlet
    // increment from u), unless that start inverts a cell.
    solver::Vector trial = u;
    if (o.predictor && u_prev.size() == n && done > t_prev) {
      solver::Vector predicted = u + ((t - done) / (done - t_prev)) * (u - u_prev);
      if (std::isfinite(energy(predicted, t))) trial.swap(predicted);
    }
    LoadStepResult step;
    step.halvings_before = halvings;
    // Each load step starts with at least Δ₀: the region of the last one
    // was sized for its final, tiny Newton steps.
    double r = std::max(radius, o.initial_radius > 0.0 ? o.initial_radius : 0.1 * extent_);
    if (attempt_load_step(t, trial, r, o, result, step)) {
      u_prev.swap(u);
      t_prev = done;
      u.swap(trial);
      radius = r;
      done = t;
      result.steps.push_back(step);
      increment = std::min(full, 2.0 * increment);  // back towards the planned increment
      halvings = 0;
      if (observer) observer(LoadPathState{done, increment, radius, u, result.steps, u_prev, t_prev});
      continue;
    }
    if (++halvings > o.max_halvings) {
      // What the last attempt ran into, from its outer iterations.
      std::map<std::string, int> notes;
      const int last = result.history.empty() ? 0 : result.history.back().load_step;
      for (const auto& h : result.history)
        if (h.load_step == last && !h.accepted) ++notes[h.note.empty() ? "not converged" : h.note];
      std::string why;
      for (const auto& [note, count] : notes) why += fmt::format("{}{} {}", why.empty() ? "" : ", ", count, note);
      result.reason = fmt::format(
          "load step to t = {:g} failed after {} halvings (last increment {:g}{}; the last attempt's rejected "
          "steps: {}); the last converged state is at t = {:g}",
          t, o.max_halvings, increment,
          o.outer == OuterLoop::newton ? "" : fmt::format(", last trust-region radius {:g}", r),
          why.empty() ? "none, out of outer iterations" : why, done);
      result.u = u;
      return result;
    }
    increment *= 0.5;
  }
  result.converged = true;
  result.reason = fmt::format("all {} load steps converged", result.steps.size());
  result.u = u;
  return result;
}

}  // namespace cmg::contact
