#include "apps/constrained_solve.hh"

#include <array>
#include <chrono>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "apps/parameters.hh"
#include "contact/mortar_pairs.hh"
#include "solver/block_structure.hh"
#include "solver/linear_multigrid.hh"
#include "solver/loop_solver.hh"
#include "solver/monotone_multigrid.hh"
#include "solver/primal_dual_active_set.hh"
#include "solver/projected_gauss_seidel.hh"
#include "solver/tnnmg.hh"
#include "transfer/basis_change.hh"
#include "transfer/mortar_coupling.hh"
#include "transfer/surface.hh"

namespace cmg::apps {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

grid::Point point3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

/// The coupling options of a [[contact.pair]] (the same on every level).
transfer::MortarOptions mortar_options(const PairInput& pin) {
  transfer::MortarOptions mo;
  mo.basis = pin.basis == "standard" ? transfer::MultiplierBasis::standard : transfer::MultiplierBasis::dual;
  mo.boundary = pin.crosspoints == "remove" ? transfer::SurfaceBoundary::remove : transfer::SurfaceBoundary::keep;
  mo.search_distance = pin.search_distance;
  return mo;
}

}  // namespace

std::unique_ptr<contact::Obstacle> make_obstacle(const RunConfig& cfg) {
  if (cfg.problem != "signorini" || !cfg.has_obstacle()) return nullptr;
  const auto& o = cfg.obstacle;
  try {
    if (o.type == "plane") return contact::make_plane_obstacle(point3(o.point), point3(o.normal));
    if (o.type == "sphere") return contact::make_sphere_obstacle(point3(o.centre), o.radius);
    if (o.type == "cylinder") return contact::make_cylinder_obstacle(point3(o.point), point3(o.axis), o.radius);
    return contact::make_expression_obstacle(contact::Expression(o.distance), 1.0);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: [obstacle]: {}", cfg.file, e.what()));
  }
}

ConstrainedLevel solve_constrained_level(const RunConfig& cfg, const grid::GridHierarchy& hierarchy, int level,
                                         contact::LinearSystem& sys, const contact::Obstacle* obstacle,
                                         const solver::Vector* initial, const solver::Vector* reference,
                                         const std::function<void(const solver::IterationRecord&)>& printer) {
  const grid::Mesh& mesh = hierarchy.level(level);
  const int d = sys.block_size;
  const long n = sys.A.rows();
  ConstrainedLevel out;
  auto t0 = Clock::now();
  // The length scale of the mesh, for tolerances on gaps and overlaps.
  double extent = 0;
  for (const auto& p : mesh.nodes) extent = std::max({extent, std::fabs(p[0]), std::fabs(p[1]), std::fabs(p[2])});

  std::optional<contact::SignoriniContact> sc;
  std::vector<solver::Matrix> prolongations;
  for (int k = 1; k <= level; ++k) prolongations.push_back(solver::expand_blocks(hierarchy.prolongation(k), d));
  solver::Vector lo, hi;
  std::vector<transfer::MortarBasisChange> changes;  // x = T_1 T_2 ... R x̃
  std::vector<contact::SignoriniContact> pair_constraints;
  if (cfg.problem == "signorini") {
    // Mortar pairs first: x = T x̂ with the slave rows changed, then the
    // rotation of all constrained nodes' frames, x̂ = R x̃. The changes are
    // composed in an order that keeps each pair's condition exact
    // (contact/mortar_pairs.hh).
    std::vector<contact::PairNodes> pair_nodes;
    std::vector<std::array<transfer::Surface, 2>> pair_surfaces;  // slave, master: built once
    for (const auto& pin : cfg.contact.pairs) {
      contact::PairNodes pn;
      pn.name = fmt::format("[{}] ({} / {})", pin.where, pin.slave, pin.master);
      try {
        pair_surfaces.push_back({transfer::make_surface(mesh, {pin.slave}), transfer::make_surface(mesh, {pin.master})});
      } catch (const std::exception& e) {
        throw InputError(fmt::format("{}: [{}]: {}", cfg.file, pin.where, e.what()));
      }
      pn.slave = pair_surfaces.back()[0].mesh_node;
      pn.master = pair_surfaces.back()[1].mesh_node;
      pair_nodes.push_back(std::move(pn));
    }
    std::vector<int> pair_order;
    try {
      pair_order = contact::mortar_pair_order(pair_nodes, mesh.n_nodes());
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: [contact]: {}", cfg.file, e.what()));
    }
    for (int pair_index : pair_order) {
      const auto& pin = cfg.contact.pairs[pair_index];
      const auto tm = Clock::now();
      const bool glued = pin.type == "glued";
      // run_config refuses this already (with the line); a RunConfig built
      // in code gets the same message here.
      if (pin.basis == "standard" && !glued)
        throw InputError(fmt::format("{}: [{}]: basis = \"standard\" is for glued pairs only (the weak "
                                     "non-penetration condition does not decouple into one box per node); use "
                                     "basis = \"dual\" for contact", cfg.file, pin.where));
      try {
        transfer::MortarCoupling coupling(std::move(pair_surfaces[pair_index][0]),
                                          std::move(pair_surfaces[pair_index][1]), mortar_options(pin));
        out.t_mortar_coupling += seconds_since(tm);
        out.mortar_summaries.push_back(coupling.summary());
        if (coupling.overlap_area() <= 0)
          std::fprintf(stderr, "contactmg: warning: [%s]: the surfaces '%s' and '%s' never meet within the search "
                       "distance; the pair is left out\n", pin.where.c_str(), pin.slave.c_str(), pin.master.c_str());
        const transfer::DofLayout layout = transfer::same_mesh_layout(coupling, mesh.n_nodes(), d);
        changes.emplace_back(coupling, layout, glued ? transfer::Interface::tied : transfer::Interface::contact);
        const auto& ch = changes.back();
        std::vector<double> dpp(mesh.n_nodes(), 0.0);
        for (std::size_t i = 0; i < layout.slave_node.size(); ++i) dpp[layout.slave_node[i]] = coupling.d_diagonal()[i];
        std::vector<double> areas;
        for (int p : ch.constrained_nodes()) {
          areas.push_back(dpp[p]);
          for (int k = 0; k < d; ++k)
            if (sys.fixed[d * p + k])
              throw std::runtime_error(fmt::format("slave node {} of '{}' has Dirichlet data: make the other side "
                                                   "the slave or move the Dirichlet boundary", p, pin.slave));
        }
        solver::Matrix At = ch.transform_matrix(sys.A);
        sys.A.swap(At);
        sys.b = ch.transform_rhs(sys.b);
        if (!prolongations.empty()) prolongations.back() = ch.transform_prolongation(prolongations.back());
        pair_constraints.emplace_back(mesh.n_nodes(), ch.constrained_nodes(), ch.constraint_normals(), ch.normal_bound(),
                                      areas, sys.fixed, d, glued);
      } catch (const std::exception& e) {
        throw InputError(fmt::format("{}: [{}]: {}", cfg.file, pin.where, e.what()));
      }
      out.t_mortar += seconds_since(tm);
      // Curved surfaces discretised independently overlap by O(h^2) at most;
      // only report what is more than round-off of the geometry.
      if (pair_constraints.back().max_penetration() > 1e-6 * extent) {
        const auto& pc = pair_constraints.back();
        const auto& q = mesh.nodes[pc.deepest_node()];
        std::fprintf(stderr,
                     "contactmg: warning: [%s]: the bodies overlap initially by up to %.4g, deepest at slave node %d "
                     "(%.6g, %.6g, %.6g); the constraint pushes them apart\n",
                     pin.where.c_str(), pc.max_penetration(), pc.deepest_node(), q[0], q[1], q[2]);
      }
    }
    // Glued pairs: the same coupling and basis change on every coarse level,
    // P̂_l = T_l⁻¹ P_l T_{l−1} without the columns of the coarse slave dofs
    // (transfer/basis_change.hh, "Coarse levels"). P_L's rows got T_L⁻¹
    // above. Contact pairs keep the change on the finest level only (their
    // slave dofs are free unless active).
    const auto tc = Clock::now();
    for (int l = level - 1; l >= 0; --l) {
      const grid::Mesh& cmesh = hierarchy.level(l);
      std::vector<transfer::MortarBasisChange> level_changes;
      try {
        for (int pair_index : pair_order) {
          const auto& pin = cfg.contact.pairs[pair_index];
          if (pin.type != "glued") continue;
          transfer::MortarCoupling coupling(cmesh, {pin.slave}, cmesh, {pin.master}, mortar_options(pin));
          if (coupling.overlap_area() <= 0) continue;
          level_changes.emplace_back(coupling, transfer::same_mesh_layout(coupling, cmesh.n_nodes(), d),
                                     transfer::Interface::tied);
        }
      } catch (const std::exception& e) {
        std::fprintf(stderr, "contactmg: warning: no mortar basis change on coarse level %d (%s); that level keeps "
                     "the nodal basis\n", l, e.what());
        level_changes.clear();
      }
      if (level_changes.empty()) continue;
      solver::Matrix& up = prolongations[l];  // level l -> l + 1
      for (const auto& ch : level_changes) up = ch.transform_prolongation_columns(up);
      std::vector<char> removed(up.cols(), 0);
      for (const auto& ch : level_changes)
        for (int p : ch.constrained_nodes())
          for (int k = 0; k < d; ++k) removed[d * p + k] = 1;
      up.prune([&](int, int col, double) { return !removed[col]; });
      up.makeCompressed();
      if (l > 0) {
        solver::Matrix& down = prolongations[l - 1];  // level l - 1 -> l
        for (const auto& ch : level_changes) down = ch.transform_prolongation(down);
      }
    }
    out.t_mortar += seconds_since(tc);
    if (obstacle) {
      contact::SignoriniOptions so;
      so.search_distance = cfg.contact.search_distance;
      so.allow_initial_penetration = cfg.obstacle.allow_initial_penetration;
      try {
        sc.emplace(mesh, cfg.contact.boundaries, *obstacle, sys.fixed, d, so);
      } catch (const std::exception& e) {
        throw InputError(fmt::format("{}: [contact]: {}", cfg.file, e.what()));
      }
      if (sc->nodes().empty())
        std::fprintf(stderr, "contactmg: warning: no node of the contact boundary lies within the search distance\n");
      for (const auto& c : sc->nodes()) out.contact_nodes.push_back(c.node);
    }
    for (const auto& pc : pair_constraints) {
      pc.rotate_system(sys.A, sys.b);
      if (!prolongations.empty()) prolongations.back() = pc.rotate_prolongation(prolongations.back());
    }
    if (sc) {
      sc->rotate_system(sys.A, sys.b);
      if (!prolongations.empty()) prolongations.back() = sc->rotate_prolongation(prolongations.back());
      sc->bounds(sys.fixed, sys.dirichlet_values, lo, hi);
    } else {
      const double inf = std::numeric_limits<double>::infinity();
      lo.setConstant(n, -inf);
      hi.setConstant(n, inf);
      for (long i = 0; i < n; ++i)
        if (sys.fixed[i]) lo[i] = hi[i] = sys.dirichlet_values[i];
    }
    for (const auto& pc : pair_constraints) pc.add_bounds(lo, hi);
  } else {
    const double inf = std::numeric_limits<double>::infinity();
    lo.setConstant(n, -inf);
    hi.setConstant(n, inf);
    try {
      std::optional<contact::Expression> up, low;
      if (cfg.obstacle.upper) up = to_expression(*cfg.obstacle.upper);
      if (cfg.obstacle.lower) low = to_expression(*cfg.obstacle.lower);
      for (long i = 0; i < n; ++i) {
        const auto& p = mesh.nodes[i];
        if (sys.fixed[i]) {
          lo[i] = hi[i] = sys.dirichlet_values[i];
          continue;
        }
        if (up) hi[i] = (*up)(p[0], p[1], p[2]);
        if (low) lo[i] = (*low)(p[0], p[1], p[2]);
        if (lo[i] > hi[i])
          throw std::runtime_error(fmt::format("lower obstacle {} above upper obstacle {} at node {} ({}, {}, {})",
                                               lo[i], hi[i], i, p[0], p[1], p[2]));
      }
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: [obstacle]: {}", cfg.file, e.what()));
    }
  }
  for (long i = 0; i < n; ++i)
    if (std::isnan(lo[i]) || std::isnan(hi[i]) || !std::isfinite(sys.b[i]))
      throw InputError(fmt::format("{}: the {} at dof {} (node {}) is not a number: check the obstacle and load data",
                                   cfg.file, !std::isfinite(sys.b[i]) ? "load" : "obstacle bound", i, i / d));
  const solver::BoxConstrainedProblem problem(sys.A, sys.b, lo, hi, d);

  solver::MultigridOptions linear;
  linear.pre_smoothing = cfg.solver.pre_smoothing;
  linear.post_smoothing = cfg.solver.post_smoothing;
  linear.cycle_gamma = cfg.solver.cycle == "W" ? 2 : 1;
  linear.block_size = d;
  std::vector<solver::Matrix> linear_prolongations;
  if (cfg.solver.compare_linear) linear_prolongations = prolongations;
  std::unique_ptr<solver::IterationStep> step;
  std::unique_ptr<solver::PrimalDualActiveSet> pdas;
  solver::TNNMG* tnnmg = nullptr;
  if (cfg.solver.type.rfind("pdas", 0) == 0) {
    solver::PdasOptions po;
    po.inner = cfg.solver.type == "pdas-mg" ? solver::PdasOptions::Inner::multigrid : solver::PdasOptions::Inner::cholmod;
    po.c = cfg.solver.pdas_c;
    po.max_steps = cfg.solver.max_iterations;
    po.tolerance = cfg.solver.tolerance;
    po.linear = linear;
    po.linear.smoother = solver::SweepDirection::symmetric;
    po.linear.post_smoothing = po.linear.pre_smoothing;
    pdas = std::make_unique<solver::PrimalDualActiveSet>(problem, std::move(prolongations), po);
  } else if (cfg.solver.type == "tnnmg") {
    solver::TnnmgOptions to;
    to.linear = linear;
    to.pre_smoothing = cfg.solver.nonlinear_pre_smoothing;
    to.post_smoothing = cfg.solver.nonlinear_post_smoothing;
    to.linear_correction = cfg.solver.linear_correction == "pcg" ? solver::TnnmgOptions::LinearCorrection::pcg
                                                                 : solver::TnnmgOptions::LinearCorrection::cycles;
    to.linear_cycles = cfg.solver.linear_steps;
    auto t = std::make_unique<solver::TNNMG>(problem, std::move(prolongations), to);
    tnnmg = t.get();
    step = std::move(t);
  } else if (cfg.solver.type == "mmg") {
    solver::MonotoneMultigridOptions mo;
    mo.pre_smoothing = cfg.solver.pre_smoothing;
    mo.post_smoothing = cfg.solver.post_smoothing;
    step = std::make_unique<solver::TruncatedMonotoneMultigrid>(problem, std::move(prolongations), mo);
  } else {
    solver::ProjectedGaussSeidelOptions po;
    po.sweeps = 1;
    po.direction = solver::SweepDirection::symmetric;
    step = std::make_unique<solver::ProjectedBlockGaussSeidel>(problem, po);
  }
  out.t_setup = seconds_since(t0);

  solver::Vector x = solver::Vector::Zero(n);
  auto to_solver_coordinates = [&](solver::Vector& v) {
    for (const auto& ch : changes) v = ch.to_transformed(v);
    for (const auto& pc : pair_constraints) pc.to_local(v);
    if (sc) sc->to_local(v);
  };
  auto to_user_coordinates = [&](solver::Vector& v) {
    if (sc) sc->to_global(v);
    for (auto it = pair_constraints.rbegin(); it != pair_constraints.rend(); ++it) it->to_global(v);
    for (auto it = changes.rbegin(); it != changes.rend(); ++it) v = it->to_original(v);
  };
  if (initial) {
    x = *initial;
    to_solver_coordinates(x);
  }
  for (long i = 0; i < n; ++i)
    if (sys.fixed[i]) x[i] = sys.dirichlet_values[i];

  solver::BoxLoopOptions bo;
  bo.loop.max_iterations = cfg.solver.max_iterations;
  bo.loop.tolerance = cfg.solver.tolerance;
  bo.loop.on_iteration = printer;
  bo.loop.relative_to_iterate = true;
  solver::Vector ref_local;
  if (reference) {
    if (reference->size() != n) throw InputError(fmt::format("{}: the reference solution has the wrong size", cfg.file));
    ref_local = *reference;
    to_solver_coordinates(ref_local);
    bo.reference = &ref_local;
  }
  t0 = Clock::now();
  if (pdas) {
    solver::PdasResult pr = pdas->solve(x);
    static_cast<solver::SolveResult&>(out.result) = pr;
    out.result.reason = std::string(solver::name(pr.stop)) + ": " + pr.reason;
    // PDAS is not monotone: count the energy increases honestly.
    long increases = 0;
    for (std::size_t k = 1; k < pr.history.size(); ++k)
      if (pr.history[k].energy > pr.history[k - 1].energy + 1e-12 * std::fabs(pr.history[k - 1].energy)) ++increases;
    out.result.energy_increases = increases;
  } else {
    out.result = solver::solve_box_loop(*step, problem, x, bo);
  }
  out.t_solve = seconds_since(t0);
  if (tnnmg) {
    const auto& t = tnnmg->phase_totals();
    out.tnnmg_phase_seconds = {t.smoothing, t.linear, t.truncation, t.line_search};
  }

  if (cfg.solver.compare_linear) {
    // The same matrix, hierarchy, cycle and tolerance, without the bounds.
    t0 = Clock::now();
    solver::LinearMultigrid mg(sys.A, sys.fixed, std::move(linear_prolongations), linear);
    out.linear_reference_setup_seconds = seconds_since(t0);
    solver::Vector y = sys.dirichlet_values;
    solver::LinearMultigridStep lstep(mg, sys.b);
    solver::EnergyNorm norm(sys.A);
    solver::LoopOptions lo;
    lo.max_iterations = cfg.solver.max_iterations;
    lo.tolerance = cfg.solver.tolerance;
    lo.relative_to_iterate = true;  // the criterion of the constrained solve
    t0 = Clock::now();
    out.linear_reference = solver::solve_loop(lstep, y, norm, lo);
    out.linear_reference_seconds = seconds_since(t0);
    out.linear_reference_energy = 0.5 * y.dot(sys.A * y) - sys.b.dot(y) + sys.energy_offset;
  }

  if (reference) {
    const solver::Vector e = x - ref_local;
    const double rn = std::sqrt(std::max(ref_local.dot(sys.A * ref_local), 0.0));
    out.reference_error = std::sqrt(std::max(e.dot(sys.A * e), 0.0)) / (rn > 0 ? rn : 1.0);
  }
  out.energy = problem.energy(x) + sys.energy_offset;
  out.n_active = problem.count_active(x);
  problem.active_set(x, out.active);
  if (sc || !pair_constraints.empty()) {
    solver::Vector r;
    problem.residual(x, r);
    const double tol = 1e-12 * std::max(extent, 1.0);
    if (sc) out.contact = contact::summarize_contact(*sc, mesh, x, r, tol);
    for (std::size_t k = 0; k < pair_constraints.size(); ++k) {
      if (pair_constraints[k].glued()) continue;
      contact::ContactSummary s = contact::summarize_contact(pair_constraints[k], mesh, x, r, tol);
      for (const auto& c : pair_constraints[k].nodes()) out.contact_nodes.push_back(c.node);
      if (!out.contact) {
        out.contact = std::move(s);
      } else {  // merge
        auto& m = *out.contact;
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
    }
    to_user_coordinates(x);
  }
  out.x = std::move(x);
  return out;
}

}  // namespace cmg::apps
