// The mortar pairs of a ContactProblem: couplings, basis changes composed in
// a valid order (contact/mortar_pairs.hh), and for glued pairs the changes
// on every coarse level (transfer/basis_change.hh, "Coarse levels").
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "contact/contact_problem.hh"
#include "contact/mortar_pairs.hh"
#include "contact/rigid_modes.hh"
#include "solver/timer.hh"
#include "transfer/surface.hh"

namespace cmg::contact {

using solver::Clock;
using solver::seconds_since;

namespace {

/// D_pp of the change's constrained nodes (their "area" for pressures).
std::vector<double> constrained_areas(const transfer::MortarCoupling& coupling, const transfer::DofLayout& layout,
                                      const transfer::MortarBasisChange& ch, int n_nodes) {
  std::vector<double> dpp(n_nodes, 0.0);
  for (std::size_t i = 0; i < layout.slave_node.size(); ++i) dpp[layout.slave_node[i]] = coupling.d_diagonal()[i];
  std::vector<double> areas;
  for (int p : ch.constrained_nodes()) areas.push_back(dpp[p]);
  return areas;
}

/// The largest diameter (longest edge) of the slave faces at mesh node `node`.
double slave_face_size_at(const transfer::Surface& s, int node) {
  const auto it = std::lower_bound(s.mesh_node.begin(), s.mesh_node.end(), node);
  const int p = static_cast<int>(it - s.mesh_node.begin());
  const int npf = s.nodes_per_face();
  double h = 0.0;
  for (int f = 0; f < s.n_faces(); ++f) {
    bool has = false;
    for (int a = 0; a < npf; ++a) has = has || s.face_node(f, a) == p;
    if (has) h = std::max(h, transfer::longest_edge(s, f));
  }
  return h;
}

}  // namespace

// Whether the Dirichlet data hold every body, bodies joined by glued pairs
// counting as one (contact alone does not hold a body: it can slide).
void ContactProblem::check_rigid_modes(const std::vector<std::array<transfer::Surface, 2>>& surfaces) const {
  const grid::Mesh& m = mesh();
  std::vector<std::pair<int, int>> glued;
  if (m.node_body.size() == m.nodes.size())
    for (std::size_t k = 0; k < surfaces.size(); ++k)
      if (pairs_[k].glued && !surfaces[k][0].mesh_node.empty() && !surfaces[k][1].mesh_node.empty())
        glued.emplace_back(m.node_body[surfaces[k][0].mesh_node[0]], m.node_body[surfaces[k][1].mesh_node[0]]);
  try {
    check_rigid_modes_fixed(m, system_->sys_.fixed, block_size_, glued);  // called from build()
  } catch (const std::exception& e) {
    throw ProblemDataError(ProblemPart::data, -1, "", e.what());
  }
}

void ContactProblem::build_pairs() {
  TransformedSystem& ts = *system_;
  const grid::Mesh& m = mesh();
  const int d = block_size_;
  std::vector<PairNodes> pair_nodes;
  std::vector<std::array<transfer::Surface, 2>> surfaces;  // slave, master: built once
  for (int k = 0; k < static_cast<int>(pairs_.size()); ++k) {
    try {
      surfaces.push_back({transfer::make_surface(m, {pairs_[k].slave}), transfer::make_surface(m, {pairs_[k].master})});
    } catch (const std::exception& e) {
      throw ProblemDataError(ProblemPart::pair, k, pair_name(k), e.what());
    }
    pair_nodes.push_back({surfaces.back()[0].mesh_node, surfaces.back()[1].mesh_node, pair_name(k)});
  }
  check_rigid_modes(surfaces);
  pair_surfaces_ = surfaces;  // for the check after a solve, on x + u
  try {
    ts.pair_order_ = mortar_pair_order(pair_nodes, m.n_nodes());
  } catch (const std::exception& e) {
    throw ProblemDataError(ProblemPart::pairs, -1, "the contact pairs", e.what());
  }
  for (int k : ts.pair_order_) {
    const PairOptions& pair = pairs_[k];
    try {
      const auto tc = Clock::now();
      transfer::MortarCoupling coupling(std::move(surfaces[k][0]), std::move(surfaces[k][1]), pair.mortar);
      info_.coupling_seconds += seconds_since(tc);
      info_.mortar_summaries.push_back(coupling.summary());
      check_pair_meets(pair, coupling.overlap_area());
      const transfer::DofLayout layout = transfer::same_mesh_layout(coupling, m.n_nodes(), d);
      ts.changes_.emplace_back(coupling, layout, pair.glued ? transfer::Interface::tied : transfer::Interface::contact);
      const auto& ch = ts.changes_.back();
      check_slave_nodes_free(pair, ch.constrained_nodes(), ts.sys_.fixed, d);
      solver::Matrix At = ch.transform_matrix(ts.sys_.A);
      ts.sys_.A.swap(At);
      ts.sys_.b = ch.transform_rhs(ts.sys_.b);
      if (!ts.prolongations_.empty()) {
        solver::Matrix changed = ch.transform_prolongation(ts.prolongations_.back());
        ts.prolongations_.back().swap(changed);
      }
      ts.pair_constraints_.emplace_back(m.n_nodes(), ch.constrained_nodes(), ch.constraint_normals(), ch.normal_bound(),
                                        constrained_areas(coupling, layout, ch, m.n_nodes()), ts.sys_.fixed, d,
                                        pair.glued);
      // Contact pairs: an overlap below the slave mesh size is an interference fit the
      // linearised constraint resolves (it pushes the bodies apart); one of
      // the size of the elements means bodies placed into each other, where
      // the gap along the slave normals no longer measures the overlap.
      // (Curved surfaces discretised independently overlap by O(h²); only
      // what is more than round-off of the geometry is reported.)
      const auto& pc = ts.pair_constraints_.back();
      if (!pair.glued && pc.max_penetration() > 1e-6 * extent_) {
        const auto& q = m.nodes[pc.deepest_node()];
        const double h = slave_face_size_at(coupling.slave(), pc.deepest_node());
        const std::string where = fmt::format("by up to {:.4g}, deepest at slave node {} ({:.6g}, {:.6g}, {:.6g})",
                                              pc.max_penetration(), pc.deepest_node(), q[0], q[1], q[2]);
        if (pc.max_penetration() > 0.5 * h)
          throw ProblemDataError(
              ProblemPart::pair, k, pair_name(k),
              fmt::format("the bodies overlap initially {}, more than half the slave face size {:.4g} there: the "
                          "bodies are placed into each other, not in contact; move them apart",
                          where, h));
        warn(ProblemPart::pair, k,
             fmt::format("the bodies overlap initially {} (an interference fit); the constraint pushes them apart",
                         where));
      }
    } catch (const ProblemDataError&) {
      throw;
    } catch (const std::exception& e) {
      throw ProblemDataError(ProblemPart::pair, k, pair_name(k), e.what());
    }
  }
}

// After a solve: the slave nodes the reference coupling gave no constraint
// (beyond the search distance then, or covered by slivers only) must not
// have passed through the master surface. They would, silently, if the
// search distance is shorter than the approach: the solve then constrains
// only the nodes within it and lets the rest of the slave surface
// interpenetrate (hertz_two_cylinders with search_distance = 1e-6: energy
// 2.69e-5 against 4.88e-5). The coupling is evaluated again on the deformed
// surfaces x + u, with the same search distance; removed rim nodes
// (crosspoints = "remove") are held by their neighbours' multipliers and are
// not checked. The tolerance: missed_by_search (contact/mortar_pairs.hh).
void ContactProblem::check_unconstrained_slave_nodes(const solver::Vector& u) const {
  const TransformedSystem& ts = *system_;
  const grid::Mesh& m = mesh();
  const int d = block_size_;
  if (d != m.dim) return;  // pairs are elasticity only
  for (std::size_t i = 0; i < ts.pair_order_.size(); ++i) {
    const int k = ts.pair_order_[i];
    const PairOptions& pair = pairs_[k];
    if (pair.glued) continue;
    std::vector<char> constrained(m.n_nodes(), 0);
    for (const auto& c : ts.pair_constraints_[i].nodes()) constrained[c.node] = 1;
    std::array<transfer::Surface, 2> s = pair_surfaces_[k];
    if (std::all_of(s[0].mesh_node.begin(), s[0].mesh_node.end(), [&](int node) { return constrained[node]; }))
      continue;
    for (transfer::Surface& surface : s)
      for (int p = 0; p < surface.n_nodes(); ++p)
        for (int c = 0; c < d; ++c) surface.x[p][c] += u[static_cast<long>(surface.mesh_node[p]) * d + c];
    // A deformed configuration the coupling rejects (faces folded by a
    // solution far outside the small-deformation range) leaves nothing to
    // check against: the check is skipped, the solve stands as it is.
    std::optional<transfer::MortarCoupling> coupled;
    try {
      coupled.emplace(std::move(s[0]), std::move(s[1]), pair.mortar);
    } catch (const std::exception&) {
      continue;
    }
    const transfer::MortarCoupling& deformed = *coupled;
    const bool rim_removed = pair.mortar.boundary == transfer::SurfaceBoundary::remove;
    const transfer::Surface& slave = deformed.slave();
    const std::vector<double> face_size = transfer::node_face_sizes(slave);
    double depth = 0.0, h_deepest = 0.0;
    int deepest = -1, missed = 0;
    for (int p = 0; p < deformed.n_slave_nodes(); ++p) {
      const int node = slave.mesh_node[p];
      const double dpp = deformed.d_diagonal()[p];
      if (constrained[node] || (rim_removed && deformed.on_surface_boundary()[p]) || dpp <= 0.0) continue;
      const double penetration = -deformed.weighted_gap()[p] / dpp;
      const double h = face_size[p];
      if (!missed_by_search(penetration, h, extent_)) continue;
      ++missed;
      if (penetration > depth) depth = penetration, deepest = node, h_deepest = h;
    }
    if (missed == 0) continue;
    throw ProblemDataError(
        ProblemPart::pair, k, pair_name(k),
        missed_slave_nodes_message(missed, depth, h_deepest, deepest, m.nodes[deepest], deformed.search_distance()));
  }
}

}  // namespace cmg::contact
