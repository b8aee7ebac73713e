// Solving a ContactProblem: start and reference in solver coordinates, the
// box solver, and the contact quantities read off the residual.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "contact/contact_problem.hh"
#include "contact/rigid_modes.hh"
#include "solver/block_structure.hh"
#include "solver/linear_multigrid.hh"
#include "solver/loop_solver.hh"
#include "solver/timer.hh"

namespace cmg::contact {

using solver::Clock;
using solver::seconds_since;

namespace {

/// Appends s to m (several constraint sets give one summary).
void merge_summary(ContactSummary& m, const ContactSummary& s) {
  m.n_contact_nodes += s.n_contact_nodes;
  m.n_active += s.n_active;
  m.pressure.insert(m.pressure.end(), s.pressure.begin(), s.pressure.end());
  m.gap.insert(m.gap.end(), s.gap.begin(), s.gap.end());
  m.active.insert(m.active.end(), s.active.begin(), s.active.end());
  for (int j = 0; j < 3; ++j) m.total_force[j] += s.total_force[j];
  m.max_pressure = std::max(m.max_pressure, s.max_pressure);
  m.contact_area += s.contact_area;
  m.contact_radius = std::max(m.contact_radius, s.contact_radius);
}

double relative_energy_error(const solver::Matrix& A, const solver::Vector& x, const solver::Vector& ref) {
  const solver::Vector e = x - ref;
  const double rn = std::sqrt(std::max(ref.dot(A * ref), 0.0));
  return std::sqrt(std::max(e.dot(A * e), 0.0)) / (rn > 0 ? rn : 1.0);
}

}  // namespace

std::shared_ptr<const Eigen::MatrixXd> ContactProblem::coarsest_near_null() {
  const TransformedSystem& ts = system();
  if (!near_null_) {
    // The coarsest mesh level's dofs are Cartesian (rotations and the
    // obstacle's frames act on the finest level only); a single level is in
    // the solver's frame, so its modes go through to_solver.
    Eigen::MatrixXd modes = rigid_modes(hierarchy_.level(0), block_size_);
    if (level_ == 0)
      for (long k = 0; k < modes.cols(); ++k) modes.col(k) = ts.to_solver(modes.col(k));
    near_null_ = std::make_shared<const Eigen::MatrixXd>(std::move(modes));
  }
  return near_null_;
}

std::unique_ptr<solver::BoxSolver> ContactProblem::make_solver(const std::string& name,
                                                               const solver::BoxSolverOptions& options) {
  const TransformedSystem& ts = system();
  solver::BoxSolverOptions o = options;
  for (solver::MultigridOptions* m : {&o.tnnmg.linear, &o.pdas.linear})
    if (m->algebraic.max_coarsest_dofs > 0 && !m->algebraic.near_null) m->algebraic.near_null = coarsest_near_null();
  return solver::make_box_solver(name, ts.problem(), ts.prolongations(), o);
}

Solution ContactProblem::solve(const std::string& solver_name, const solver::BoxSolverOptions& solver_options,
                               const ContactSolveOptions& options) {
  auto s = make_solver(solver_name, solver_options);
  return solve(*s, options);
}

Solution ContactProblem::solve(solver::BoxSolver& box_solver, const ContactSolveOptions& options) {
  const TransformedSystem& ts = system();
  const long n = n_dofs_;
  for (const auto* v : {&options.initial, &options.reference})
    if (v->size() != 0 && v->size() != n)
      throw std::invalid_argument(
          fmt::format("ContactProblem::solve: a start or reference vector has {} entries, "
                      "the problem {}",
                      v->size(), n));
  solver::Vector x = options.initial.size() ? ts.to_solver(options.initial) : solver::Vector::Zero(n);
  for (long i = 0; i < n; ++i)
    if (ts.fixed()[i]) x[i] = ts.fixed_values()[i];
  solver::BoxLoopOptions bo;
  bo.loop.max_iterations = options.max_iterations;
  bo.loop.tolerance = options.tolerance;
  bo.loop.on_iteration = options.on_iteration;
  bo.loop.relative_to_iterate = true;
  bo.loop.discretization_stop = options.discretization_stop && options.initial.size() != 0;
  bo.loop.discretization_fraction = options.discretization_fraction;
  solver::Vector ref;
  if (options.reference.size()) {
    ref = ts.to_solver(options.reference);
    bo.reference = &ref;
  }
  Solution s;
  s.level = level_;
  const auto t0 = Clock::now();
  s.result = box_solver.solve(x, bo);
  s.solve_seconds = seconds_since(t0);
  s.phase_seconds = box_solver.phase_seconds();
  if (ref.size()) s.reference_error = relative_energy_error(ts.matrix(), x, ref);
  s.energy = ts.energy(x);
  s.n_active = ts.problem().count_active(x);
  ts.problem().active_set(x, s.active);
  summarize(x, s);
  s.u = ts.to_global(x);
  if (!ts.pair_constraints_.empty()) check_unconstrained_slave_nodes(s.u);
  if (ts.obstacle_) check_unconstrained_obstacle_nodes(s.u);
  return s;
}

// After a solve: the contact-boundary nodes beyond the search distance
// must not have passed into the obstacle (contact/signorini.hh,
// missed_obstacle_nodes; 3D Hertz pushed by 0.3 with search_distance = 0.05
// gave a contact radius of 0.31 against Hertz's 0.55, silently).
void ContactProblem::check_unconstrained_obstacle_nodes(const solver::Vector& u) const {
  const SignoriniContact& c = *system_->obstacle_;
  const grid::Mesh& m = mesh();
  const int d = block_size_;
  const MissedObstacleNodes missed = missed_obstacle_nodes(
      c.outside_nodes(), c.outside_areas(), m.dim,
      [&](int p) {
        grid::Point y = m.nodes[p];
        for (int k = 0; k < d; ++k) y[k] += u[static_cast<long>(d) * p + k];
        return obstacle_penetration(*obstacle_, y, m.dim);
      },
      extent_);
  if (missed.count == 0) return;
  throw ProblemDataError(
      ProblemPart::obstacle, -1, "contact with the obstacle",
      missed_obstacle_nodes_message(missed.count, missed.depth, missed.face_size, missed.node, m.nodes[missed.node],
                                    obstacle_options_.signorini.search_distance));
}

void ContactProblem::summarize(const solver::Vector& x, Solution& s) const {
  const TransformedSystem& ts = *system_;
  if (!ts.obstacle_ && ts.pair_constraints_.empty()) return;
  solver::Vector r;
  ts.problem().residual(x, r);
  // Gaps of converged solutions are round-off of the geometry's size.
  const double tol = 1e-12 * std::max(extent_, 1.0);
  if (ts.obstacle_) {
    s.contact = summarize_contact(*ts.obstacle_, mesh(), x, r, tol);
    for (const auto& c : ts.obstacle_->nodes()) s.contact_nodes.push_back(c.node);
  }
  for (const auto& pc : ts.pair_constraints_) {
    if (pc.glued()) continue;
    const ContactSummary sum = summarize_contact(pc, mesh(), x, r, tol);
    for (const auto& c : pc.nodes()) s.contact_nodes.push_back(c.node);
    if (!s.contact)
      s.contact = sum;
    else
      merge_summary(*s.contact, sum);
  }
}

LinearReference ContactProblem::solve_without_constraints(const solver::MultigridOptions& multigrid,
                                                          const ContactSolveOptions& options) {
  const TransformedSystem& ts = system();
  LinearReference out;
  auto t0 = Clock::now();
  solver::MultigridOptions mo = multigrid;
  mo.block_size = block_size_;
  if (mo.algebraic.max_coarsest_dofs > 0 && !mo.algebraic.near_null) mo.algebraic.near_null = coarsest_near_null();
  solver::LinearMultigrid mg(ts.matrix(), ts.fixed(), ts.prolongations(), mo);
  out.setup_seconds = seconds_since(t0);
  solver::Vector y = ts.fixed_values();
  solver::LinearMultigridStep step(mg, ts.rhs());
  solver::EnergyNorm norm(ts.matrix());
  solver::LoopOptions lo;
  lo.max_iterations = options.max_iterations;
  lo.tolerance = options.tolerance;
  lo.relative_to_iterate = true;  // the criterion of the constrained solve
  t0 = Clock::now();
  out.result = solver::solve_loop(step, y, norm, lo);
  out.solve_seconds = seconds_since(t0);
  out.energy = ts.energy(y);
  return out;
}

solver::Vector ContactProblem::prolongate(const Solution& coarser) const {
  if (coarser.level > level_ || coarser.level < 0)
    throw std::invalid_argument(
        fmt::format("ContactProblem::prolongate: a solution of level {} onto level {}", coarser.level, level_));
  solver::Vector v = coarser.u;
  const int d = block_size_;
  for (int k = coarser.level + 1; k <= level_; ++k) {
    // w = (P_k ⊗ I_d) v straight from the node matrix (no expanded copy).
    const grid::NodeMatrix& P = hierarchy_.prolongation(k);
    if (P.cols() * d != v.size())
      throw std::invalid_argument("ContactProblem::prolongate: the solution does not belong to this hierarchy");
    solver::Vector w = solver::Vector::Zero(P.rows() * d);
    const int *po = P.outerIndexPtr(), *pi = P.innerIndexPtr();
    const double* pv = P.valuePtr();
    for (Eigen::Index i = 0; i < P.rows(); ++i)
      for (int q = po[i]; q < po[i + 1]; ++q)
        for (int c = 0; c < d; ++c) w[i * d + c] += pv[q] * v[static_cast<Eigen::Index>(pi[q]) * d + c];
    v.swap(w);
  }
  if (v.size() != n_dofs_)
    throw std::invalid_argument("ContactProblem::prolongate: the solution does not belong to this hierarchy");
  const LinearSystem& s = system_ ? system_->sys_ : input_;
  for (long i = 0; i < n_dofs_; ++i)
    if (s.fixed[i]) v[i] = s.dirichlet_values[i];
  return v;
}

}  // namespace cmg::contact
