#include "contact/contact_problem.hh"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "contact/mortar_pairs.hh"
#include "solver/block_structure.hh"
#include "solver/linear_multigrid.hh"
#include "solver/timer.hh"
#include "transfer/surface.hh"

namespace cmg::contact {

using solver::Clock;
using solver::seconds_since;

ProblemDataError::ProblemDataError(ProblemPart part, int index, std::string entity, const std::string& message)
    : std::runtime_error(entity.empty() ? message : entity + ": " + message),
      part_(part),
      index_(index),
      message_(message) {}

ContactProblem::ContactProblem(const grid::GridHierarchy& hierarchy, int level, LinearSystem system)
    : hierarchy_(hierarchy), level_(level), input_(std::move(system)) {
  if (level < 0 || level >= hierarchy.n_levels())
    throw std::invalid_argument(
        fmt::format("ContactProblem: level {} outside the hierarchy (0..{})", level, hierarchy.n_levels() - 1));
  n_dofs_ = static_cast<long>(input_.b.size());
  block_size_ = input_.block_size;
  if (n_dofs_ != static_cast<long>(mesh().n_nodes()) * block_size_ || input_.A.rows() != n_dofs_)
    throw std::invalid_argument(fmt::format("ContactProblem: the system has {} dofs, level {} has {} nodes × {}",
                                            n_dofs_, level, mesh().n_nodes(), block_size_));
  for (const auto& p : mesh().nodes) extent_ = std::max({extent_, std::fabs(p[0]), std::fabs(p[1]), std::fabs(p[2])});
}

void ContactProblem::require_unbuilt(const char* what) const {
  if (system_) throw std::logic_error(std::string("ContactProblem::") + what + " after the system was built");
}

void ContactProblem::add_obstacle(std::shared_ptr<const Obstacle> obstacle, ObstacleContactOptions options) {
  require_unbuilt("add_obstacle");
  if (!obstacle) throw std::invalid_argument("ContactProblem::add_obstacle: no obstacle");
  if (obstacle_) throw std::invalid_argument("ContactProblem::add_obstacle: one rigid obstacle per problem");
  obstacle_ = std::move(obstacle);
  obstacle_options_ = std::move(options);
}

void ContactProblem::add_pair(PairOptions pair) {
  require_unbuilt("add_pair");
  const int k = static_cast<int>(pairs_.size());
  try {
    check_pair_options(pair);
  } catch (const std::exception& e) {
    throw ProblemDataError(ProblemPart::pair, k, fmt::format("pair {} ({} / {})", k, pair.slave, pair.master),
                           e.what());
  }
  pairs_.push_back(std::move(pair));
}

void ContactProblem::set_bounds(std::optional<Expression> lower, std::optional<Expression> upper) {
  require_unbuilt("set_bounds");
  lower_ = std::move(lower);
  upper_ = std::move(upper);
}

std::string ContactProblem::pair_name(int k) const {
  return fmt::format("pair {} ({} / {})", k, pairs_[k].slave, pairs_[k].master);
}

void ContactProblem::warn(ProblemPart part, int index, std::string message) {
  info_.warnings.push_back({part, index, std::move(message)});
}

const TransformedSystem& ContactProblem::system() {
  if (!system_) build();
  return *system_;
}

const ContactSetupInfo& ContactProblem::setup_info() {
  system();
  return info_;
}

void ContactProblem::build() {
  const auto t0 = Clock::now();
  system_.reset(new TransformedSystem());
  TransformedSystem& ts = *system_;
  ts.sys_ = std::move(input_);
  // Swapped in: a push_back of a sparse matrix (and every regrowth of the
  // vector) would copy it, Eigen 3.4's SparseMatrix having no move.
  ts.prolongations_.resize(level_);
  for (int k = 1; k <= level_; ++k) {
    solver::Matrix P = solver::expand_blocks(hierarchy_.prolongation(k), block_size_);
    ts.prolongations_[k - 1].swap(P);
  }
  if (!pairs_.empty()) {
    const auto tm = Clock::now();
    build_pairs();  // checks the rigid modes with the glued pairs
    for (std::string& message :
         add_coarse_glued_changes(hierarchy_, level_, pairs_, ts.pair_order_, block_size_, ts.prolongations_))
      warn(ProblemPart::pairs, -1, std::move(message));
    info_.mortar_seconds = seconds_since(tm);
  } else {
    check_rigid_modes({});
  }
  build_obstacle();
  // Rotations after all basis changes: x̂ = R x̃ (pairs, then the obstacle).
  for (const auto& pc : ts.pair_constraints_) {
    pc.rotate_system(ts.sys_.A, ts.sys_.b);
    if (!ts.prolongations_.empty()) {
      solver::Matrix rotated = pc.rotate_prolongation(ts.prolongations_.back());
      ts.prolongations_.back().swap(rotated);
    }
  }
  if (ts.obstacle_) {
    ts.obstacle_->rotate_system(ts.sys_.A, ts.sys_.b);
    if (!ts.prolongations_.empty()) {
      solver::Matrix rotated = ts.obstacle_->rotate_prolongation(ts.prolongations_.back());
      ts.prolongations_.back().swap(rotated);
    }
  }
  build_bounds();
  ts.finish();
  info_.seconds = seconds_since(t0);
}

void ContactProblem::build_obstacle() {
  if (!obstacle_) return;
  TransformedSystem& ts = *system_;
  try {
    ts.obstacle_.emplace(mesh(), obstacle_options_.boundaries, *obstacle_, ts.sys_.fixed, block_size_,
                         obstacle_options_.signorini);
  } catch (const std::exception& e) {
    throw ProblemDataError(ProblemPart::obstacle, -1, "contact with the obstacle", e.what());
  }
  if (ts.obstacle_->nodes().empty())
    warn(ProblemPart::obstacle, -1, "no node of the contact boundary lies within the search distance");
}

void ContactProblem::build_bounds() {
  TransformedSystem& ts = *system_;
  const long n = n_dofs_;
  const double inf = std::numeric_limits<double>::infinity();
  ts.lo_.setConstant(n, -inf);
  ts.hi_.setConstant(n, inf);
  if (ts.obstacle_) {
    ts.obstacle_->bounds(ts.sys_.fixed, ts.sys_.dirichlet_values, ts.lo_, ts.hi_);
  } else {
    for (long i = 0; i < n; ++i)
      if (ts.sys_.fixed[i]) ts.lo_[i] = ts.hi_[i] = ts.sys_.dirichlet_values[i];
  }
  for (const auto& pc : ts.pair_constraints_) pc.add_bounds(ts.lo_, ts.hi_);
  if (!lower_ && !upper_) return;
  if (block_size_ != 1)
    throw ProblemDataError(ProblemPart::bounds, -1, "the obstacle bounds", "bounds need a scalar problem");
  try {
    for (long i = 0; i < n; ++i) {
      const auto& p = mesh().nodes[i];
      if (ts.sys_.fixed[i]) {  // the Dirichlet value must lie within the obstacles: else no solution exists
        const double g = ts.sys_.dirichlet_values[i], slack = 1e-12 * std::max(1.0, std::fabs(g));
        const double lo = lower_ ? (*lower_)(p[0], p[1], p[2]) : -inf, hi = upper_ ? (*upper_)(p[0], p[1], p[2]) : inf;
        if (g < lo - slack || g > hi + slack)
          throw std::runtime_error(
              fmt::format("the Dirichlet value {} at node {} ({}, {}, {}) lies {} obstacle {}: "
                          "the problem has no solution",
                          g, i, p[0], p[1], p[2], g < lo ? "below the lower" : "above the upper", g < lo ? lo : hi));
        continue;
      }
      if (upper_) ts.hi_[i] = (*upper_)(p[0], p[1], p[2]);
      if (lower_) ts.lo_[i] = (*lower_)(p[0], p[1], p[2]);
      for (const auto& [e, v, which] :
           {std::tuple{&lower_, ts.lo_[i], "lower"}, std::tuple{&upper_, ts.hi_[i], "upper"}})
        if (std::isnan(v))
          throw std::runtime_error(fmt::format("the {} obstacle '{}' is not a number at node {} ({}, {}, {})", which,
                                               (*e)->text(), i, p[0], p[1], p[2]));
      if (ts.lo_[i] > ts.hi_[i])
        throw std::runtime_error(fmt::format("lower obstacle {} above upper obstacle {} at node {} ({}, {}, {})",
                                             ts.lo_[i], ts.hi_[i], i, p[0], p[1], p[2]));
    }
  } catch (const std::exception& e) {
    throw ProblemDataError(ProblemPart::bounds, -1, "the obstacle bounds", e.what());
  }
}

void TransformedSystem::finish() {
  const int d = sys_.block_size;
  for (long i = 0; i < n_dofs(); ++i)
    if (std::isnan(lo_[i]) || std::isnan(hi_[i]) || !std::isfinite(sys_.b[i]))
      throw ProblemDataError(ProblemPart::data, -1, "",
                             fmt::format("the {} at dof {} (node {}) is not a number: check the obstacle and load data",
                                         !std::isfinite(sys_.b[i]) ? "load" : "obstacle bound", i, i / d));
  problem_ =
      std::make_unique<solver::BoxConstrainedProblem>(sys_.A, std::move(sys_.b), std::move(lo_), std::move(hi_), d);
}

solver::Vector TransformedSystem::to_solver(const solver::Vector& u) const {
  if (u.size() != n_dofs())
    throw std::invalid_argument(
        fmt::format("TransformedSystem::to_solver: {} entries, the system has {}", u.size(), n_dofs()));
  solver::Vector v = u;
  for (const auto& ch : changes_) v = ch.to_transformed(v);
  for (const auto& pc : pair_constraints_) pc.to_local(v);
  if (obstacle_) obstacle_->to_local(v);
  return v;
}

solver::Vector TransformedSystem::to_global(const solver::Vector& x) const {
  if (x.size() != n_dofs())
    throw std::invalid_argument(
        fmt::format("TransformedSystem::to_global: {} entries, the system has {}", x.size(), n_dofs()));
  solver::Vector v = x;
  if (obstacle_) obstacle_->to_global(v);
  for (auto it = pair_constraints_.rbegin(); it != pair_constraints_.rend(); ++it) it->to_global(v);
  for (auto it = changes_.rbegin(); it != changes_.rend(); ++it) v = it->to_original(v);
  return v;
}

double TransformedSystem::energy(const solver::Vector& x) const { return problem_->energy(x) + sys_.energy_offset; }

}  // namespace cmg::contact
