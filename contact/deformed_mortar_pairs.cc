#include "contact/deformed_mortar_pairs.hh"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>

#include "contact/contact_problem.hh"
#include "solver/block_structure.hh"
#include "solver/timer.hh"

namespace cmg::contact {

namespace {

/// The mean over the faces of their longest edge.
double mean_face_size(const transfer::Surface& s) {
  double sum = 0.0;
  for (int f = 0; f < s.n_faces(); ++f) sum += transfer::longest_edge(s, f);
  return s.n_faces() > 0 ? sum / s.n_faces() : std::numeric_limits<double>::infinity();
}

/// The surface moved to the state u: y = x + u at each node.
transfer::Surface moved(transfer::Surface s, const solver::Vector& u, int d) {
  for (int i = 0; i < s.n_nodes(); ++i)
    for (int c = 0; c < d; ++c) s.x[i][c] += u[static_cast<long>(s.mesh_node[i]) * d + c];
  return s;
}

}  // namespace

DeformedMortarPairs::DeformedMortarPairs(const grid::GridHierarchy& hierarchy, int level,
                                         std::vector<PairOptions> pairs, const solver::DofMask& fixed)
    : hierarchy_(hierarchy),
      level_(level),
      d_(hierarchy.level(level).dim),
      pairs_(std::move(pairs)),
      fixed_(fixed),
      face_size_(std::numeric_limits<double>::infinity()) {
  const grid::Mesh& m = hierarchy.level(level);
  std::vector<PairNodes> nodes;
  for (int k = 0; k < static_cast<int>(pairs_.size()); ++k) {
    const PairOptions& pair = pairs_[k];
    try {
      check_pair_options(pair);
      surfaces_.push_back({transfer::make_surface(m, {pair.slave}), transfer::make_surface(m, {pair.master})});
    } catch (const std::exception& e) {
      throw ProblemDataError(ProblemPart::pair, k, pair_name(k), e.what());
    }
    nodes.push_back({surfaces_.back()[0].mesh_node, surfaces_.back()[1].mesh_node, pair_name(k)});
    if (!pair.glued)
      face_size_ = std::min({face_size_, mean_face_size(surfaces_.back()[0]), mean_face_size(surfaces_.back()[1])});
  }
  try {
    order_ = mortar_pair_order(nodes, m.n_nodes());
  } catch (const std::exception& e) {
    throw ProblemDataError(ProblemPart::pairs, -1, "the contact pairs", e.what());
  }
  prolongations_.resize(level);
  for (int k = 1; k <= level; ++k) {
    solver::Matrix P = solver::expand_blocks(hierarchy.prolongation(k), d_);
    prolongations_[k - 1].swap(P);
  }
  add_coarse_glued_changes(hierarchy, level, pairs_, order_, d_, prolongations_);
  glued_index_.assign(pairs_.size(), -1);
  for (int k : order_) {
    if (!pairs_[k].glued) continue;
    try {
      const transfer::MortarCoupling coupling(surfaces_[k][0], surfaces_[k][1], pairs_[k].mortar);
      if (coupling.overlap_area() <= 0)
        throw std::runtime_error("the glued surfaces do not overlap within the search distance");
      glued_index_[k] = static_cast<int>(glued_changes_.size());
      glued_changes_.emplace_back(coupling, transfer::same_mesh_layout(coupling, m.n_nodes(), d_),
                                  transfer::Interface::tied);
    } catch (const std::exception& e) {
      throw ProblemDataError(ProblemPart::pair, k, pair_name(k), e.what());
    }
  }
}

std::string DeformedMortarPairs::pair_name(int k) const {
  return fmt::format("pair {} ({} / {})", k, pairs_[k].slave, pairs_[k].master);
}

PairLinearisation DeformedMortarPairs::linearise(const solver::Vector& u, bool projection_derivative,
                                                 bool keep_points) const {
  const auto t0 = solver::Clock::now();
  const grid::Mesh& m = hierarchy_.level(level_);
  PairLinearisation l;
  for (int k : order_) {
    const PairOptions& pair = pairs_[k];
    try {
      std::shared_ptr<const transfer::MortarCoupling> coupling;
      if (pair.glued) {
        l.changes.push_back(glued_changes_[glued_index_[k]]);
      } else {
        transfer::MortarOptions mo = pair.mortar;
        mo.keep_integration_points = keep_points;
        coupling = std::make_shared<const transfer::MortarCoupling>(moved(surfaces_[k][0], u, d_),
                                                                    moved(surfaces_[k][1], u, d_), mo);
        l.changes.emplace_back(*coupling, transfer::same_mesh_layout(*coupling, m.n_nodes(), d_),
                               transfer::Interface::contact);
      }
      const transfer::MortarBasisChange& ch = l.changes.back();
      // D_pp (pressures) and Σ_q D_pq / D_pp (forces) of the constrained nodes.
      const transfer::Surface& slave = surfaces_[k][0];
      std::vector<double> areas, sums, scales;
      std::vector<grid::Point> directions = ch.constraint_normals();
      std::vector<double> bounds = ch.normal_bound();
      int index = 0;
      check_slave_nodes_free(pair, ch.constrained_nodes(), fixed_, d_);
      for (int p : ch.constrained_nodes()) {
        const int c_index = index++;
        if (!coupling) {
          areas.push_back(1.0);
          sums.push_back(1.0);
          scales.push_back(1.0);
          continue;
        }
        const int i = static_cast<int>(std::lower_bound(slave.mesh_node.begin(), slave.mesh_node.end(), p) -
                                       slave.mesh_node.begin());
        const double dpp = coupling->d_diagonal()[i];
        areas.push_back(dpp);
        double row = 0.0;
        for (transfer::Matrix::InnerIterator it(coupling->D(), i); it; ++it) row += it.value();
        double scale = 1.0 / dpp;
        if (projection_derivative) {
          // c_p / Σ_q D_pq: the mean of m/(n·m) over p's support (see top).
          const grid::Point& c = coupling->constraint_directions()[i];
          const double len = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
          if (len > 0.0) {
            directions[c_index] = {c[0] / len, c[1] / len, c[2] / len};
            bounds[c_index] = coupling->weighted_gap()[i] / dpp * (row / len);
            scale = row / (dpp * len);
          }
        }
        sums.push_back(row / dpp);
        scales.push_back(scale);
      }
      l.constraints.emplace_back(m.n_nodes(), ch.constrained_nodes(), directions, bounds, areas, fixed_, d_,
                                 pair.glued);
      l.d_diagonal_sums.push_back(std::move(sums));
      l.gap_scales.push_back(std::move(scales));
      l.couplings.push_back(keep_points ? coupling : nullptr);  // only multiplier_hessian() needs it
      l.statistics.push_back(coupling ? coupling->statistics() : transfer::MortarStatistics{});
      l.overlap_areas.push_back(coupling ? coupling->overlap_area() : 0.0);
      l.order.push_back(k);
      if (!pair.glued)
        for (std::size_t c = 0; c < ch.normal_bound().size(); ++c)
          if (-ch.normal_bound()[c] > l.infeasibility) {
            l.infeasibility = -ch.normal_bound()[c];
            l.deepest_pair = k;
            l.deepest_node = ch.constrained_nodes()[c];
          }
    } catch (const ProblemDataError&) {
      throw;
    } catch (const std::exception& e) {
      throw ProblemDataError(ProblemPart::pair, k, pair_name(k), e.what());
    }
  }
  l.seconds = solver::seconds_since(t0);
  return l;
}

solver::Matrix DeformedMortarPairs::multiplier_hessian(const PairLinearisation& l, const solver::Vector& residual,
                                                       const std::vector<char>& active, double touch_tolerance,
                                                       std::vector<std::vector<double>>& mu) const {
  const long n = residual.size();
  solver::Vector r = residual;
  for (const auto& ch : l.changes) r = ch.transform_rhs(r);
  std::vector<Eigen::Triplet<double>> t;
  mu.assign(l.constraints.size(), {});
  for (std::size_t e = 0; e < l.constraints.size(); ++e) {
    const auto& nodes = l.constraints[e].nodes();
    mu[e].assign(nodes.size(), 0.0);
    const int k = l.order[e];
    if (pairs_[k].glued) continue;
    if (!l.couplings[e])
      throw std::logic_error("DeformedMortarPairs::multiplier_hessian: linearise() did not keep the points");
    const transfer::MortarCoupling& c = *l.couplings[e];
    const transfer::Surface& slave = surfaces_[k][0];
    const transfer::Surface& master = surfaces_[k][1];
    std::vector<double> lambda(slave.n_nodes(), 0.0);
    bool any = false;
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const ContactNode& cn = nodes[i];
      if (!active[cn.node] && cn.gap > touch_tolerance) continue;
      double m = 0.0;
      for (int a = 0; a < d_; ++a) m += r[static_cast<long>(d_) * cn.node + a] * cn.normal[a];
      if (!(m > 0.0)) continue;
      mu[e][i] = m;
      const int s = static_cast<int>(std::lower_bound(slave.mesh_node.begin(), slave.mesh_node.end(), cn.node) -
                                     slave.mesh_node.begin());
      lambda[s] = m * l.gap_scales[e][i];
      any = true;
    }
    if (!any) continue;
    const transfer::WeightedGapDerivatives dv = c.weighted_gap_derivatives(lambda);
    const int ns = slave.n_nodes();
    auto dof = [&](int i) {
      const int node = i / d_;
      return static_cast<long>(d_) * (node < ns ? slave.mesh_node[node] : master.mesh_node[node - ns]) + i % d_;
    };
    for (int row = 0; row < dv.hessian.outerSize(); ++row)
      for (transfer::Matrix::InnerIterator it(dv.hessian, row); it; ++it)
        t.emplace_back(static_cast<int>(dof(row)), static_cast<int>(dof(it.col())), -it.value());
  }
  solver::Matrix K(n, n);
  K.setFromTriplets(t.begin(), t.end());
  return K;
}

solver::Matrix DeformedMortarPairs::transform_multiplier_hessian(const PairLinearisation& l, const solver::Matrix& K,
                                                                 const std::vector<std::vector<double>>& mu,
                                                                 const solver::DofMask& fixed) const {
  solver::Matrix A = K;
  for (int r = 0; r < A.outerSize(); ++r)
    for (solver::Matrix::InnerIterator it(A, r); it; ++it)
      if (fixed[r] || fixed[it.col()]) it.valueRef() = 0.0;
  solver::Vector b = solver::Vector::Zero(A.rows());
  for (const auto& ch : l.changes) {
    solver::Matrix T = ch.transform_matrix(A);
    A.swap(T);
  }
  for (const auto& pc : l.constraints) pc.rotate_system(A, b);
  solver::DofMask cut(A.rows(), 0);
  for (std::size_t e = 0; e < l.constraints.size(); ++e)
    if (!l.constraints[e].glued())
      for (const ContactNode& c : l.constraints[e].nodes()) cut[static_cast<long>(d_) * c.node + c.component] = 1;
  for (int r = 0; r < A.outerSize(); ++r)
    for (solver::Matrix::InnerIterator it(A, r); it; ++it)
      if (cut[r] || cut[it.col()]) it.valueRef() = 0.0;
  return A;
}

void DeformedMortarPairs::transform(const PairLinearisation& l, solver::Matrix& H, solver::Vector& b,
                                    solver::Matrix* finest) const {
  for (const auto& ch : l.changes) {
    solver::Matrix A = ch.transform_matrix(H);
    H.swap(A);
    b = ch.transform_rhs(b);
    if (finest) {
      solver::Matrix P = ch.transform_prolongation(*finest);
      finest->swap(P);
    }
  }
  for (const auto& pc : l.constraints) {
    pc.rotate_system(H, b);
    if (finest) {
      solver::Matrix P = pc.rotate_prolongation(*finest);
      finest->swap(P);
    }
  }
}

void DeformedMortarPairs::to_global(const PairLinearisation& l, solver::Vector& delta) const {
  for (auto it = l.constraints.rbegin(); it != l.constraints.rend(); ++it) it->to_global(delta);
  for (auto it = l.changes.rbegin(); it != l.changes.rend(); ++it) delta = it->to_original(delta);
}

void DeformedMortarPairs::add_bounds(const PairLinearisation& l, const solver::Vector& u, solver::Vector& lower,
                                     solver::Vector& upper, solver::DofMask& equality) const {
  solver::Vector v;  // u in the solver's coordinates, for the glued ties' violation
  for (std::size_t e = 0; e < l.constraints.size(); ++e) {
    const SignoriniContact& pc = l.constraints[e];
    pc.add_bounds(lower, upper);
    if (!pc.glued()) continue;
    if (v.size() == 0) {
      v = u;
      for (const auto& ch : l.changes) v = ch.to_transformed(v);
      for (const auto& c : l.constraints) c.to_local(v);
    }
    for (const auto& c : pc.nodes())
      for (int k = 0; k < d_; ++k) {
        const long j = static_cast<long>(d_) * c.node + k;
        lower[j] = upper[j] = -v[j];
        equality[j] = 1;
      }
  }
}

void DeformedMortarPairs::pair_forces(const PairLinearisation& l, const solver::Vector& residual,
                                      double touch_tolerance, std::vector<grid::Point>& force,
                                      std::vector<int>& touching) const {
  // In the pairs' coordinates the residual r̃ = Tᵀ r at a constrained slave
  // node p is the reaction of p's constraint alone; T⁻ᵀ = (I − E)ᵀ spreads
  // it back as r̃_p on p, r̃_p D_pb / D_pp on the slave surface's removed
  // rim nodes b and −r̃_p M_pk / D_pp on the master nodes k (Σ_k M_pk =
  // Σ_q D_pq). So the master pushes the slave body with −Σ_p r̃_p Σ_q D_pq / D_pp
  // (r = t f − ∇E: the body's internal forces balance loads and contact).
  solver::Vector r = residual;
  for (const auto& ch : l.changes) r = ch.transform_rhs(r);
  force.assign(pairs_.size(), grid::Point{0, 0, 0});
  touching.assign(pairs_.size(), 0);
  for (std::size_t e = 0; e < l.constraints.size(); ++e) {
    const int k = l.order[e];
    if (pairs_[k].glued) continue;
    const auto& nodes = l.constraints[e].nodes();
    for (std::size_t i = 0; i < nodes.size(); ++i) {
      const double s = l.d_diagonal_sums[e][i];
      for (int c = 0; c < d_; ++c) force[k][c] -= r[static_cast<long>(d_) * nodes[i].node + c] * s;
      if (nodes[i].gap <= touch_tolerance) ++touching[k];
    }
  }
}

}  // namespace cmg::contact
