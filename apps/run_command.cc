#include "apps/run_command.hh"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <set>

#include <fmt/format.h>

#include "apps/constrained_solve.hh"
#include "apps/hertz_report.hh"
#include "apps/json.hh"
#include "apps/memory.hh"
#include "apps/mesh_input.hh"
#include "apps/parameters.hh"
#include "apps/run_config.hh"
#include "apps/solution_file.hh"
#include "apps/xdmf_writer.hh"
#include "contact/assembly.hh"
#include "contact/material.hh"
#include "contact/error_norms.hh"
#include "contact/postprocess.hh"
#include "contact/rigid_modes.hh"
#include "grid/bodies.hh"
#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"
#include "solver/block_structure.hh"
#include "solver/cg.hh"
#include "solver/direct_solver.hh"
#include "solver/linear_multigrid.hh"
#include "solver/loop_solver.hh"
#include "transfer/surface.hh"

namespace cmg::apps {
namespace {

using Clock = std::chrono::steady_clock;
double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

/// The mesh-independent part of the problem: materials and boundary data
/// resolved against the mesh's physical names.
struct ProblemData {
  int block_size = 1;
  std::map<int, contact::LinearElasticMaterial> elastic;
  std::map<int, double> conductivity;
  std::vector<contact::BoundaryCondition> conditions;
  contact::VectorExpression body_force;
  contact::Expression source{0.0};
};

/// forced: material id -> [materials.NAME] given by a [[body]]'s material key
/// (takes precedence over the volume names).
ProblemData resolve_problem(const RunConfig& c, const grid::Mesh& mesh, const std::map<int, std::string>& forced) {
  ProblemData p;
  const bool elastic = c.problem == "elasticity" || c.problem == "signorini";
  p.block_size = elastic ? mesh.dim : 1;
  // Materials by physical name; "default" covers every id not named.
  std::set<int> ids(mesh.cell_material.begin(), mesh.cell_material.end());
  const MaterialInput* fallback = nullptr;
  std::map<int, const MaterialInput*> chosen;
  for (const auto& m : c.materials) {
    if (m.name == "default") {
      fallback = &m;
      continue;
    }
    bool for_body = false;
    for (const auto& b : c.bodies) for_body = for_body || b.material == m.name;
    auto it = mesh.material_names.find(m.name);
    if (it == mesh.material_names.end() && for_body) continue;
    if (it == mesh.material_names.end()) {
      std::vector<std::string> names;
      for (auto& [n, id] : mesh.material_names) names.push_back(n);
      throw InputError(fmt::format("{}: [materials.{}]: the mesh '{}' has no volume named '{}' (it has: {})",
                                   c.file, m.name, c.mesh_file, m.name,
                                   names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
    }
    chosen[it->second] = &m;
  }
  for (const auto& [id, name] : forced)
    for (const auto& m : c.materials)
      if (m.name == name) chosen[id] = &m;
  for (int id : ids) {
    const MaterialInput* m = chosen.count(id) ? chosen[id] : fallback;
    if (!m)
      throw InputError(fmt::format("{}: [materials]: no material for the cells with material id {} of '{}' "
                                   "(name them, or give [materials.default])",
                                   c.file, id, c.mesh_file));
    if (elastic) {
      contact::LinearElasticMaterial mat{m->young, m->poisson};
      mat.validate(m->name);
      p.elastic[id] = mat;
    } else {
      p.conductivity[id] = m->conductivity;
    }
  }
  for (const auto& b : c.boundaries) {
    if (!mesh.boundary_names.count(b.name)) {
      std::vector<std::string> names;
      for (auto& [n, id] : mesh.boundary_names) names.push_back(n);
      throw InputError(fmt::format("{}: [{}]: the mesh '{}' has no boundary named '{}' (it has: {})", c.file,
                                   b.where, c.mesh_file, b.name,
                                   names.empty() ? std::string("none") : fmt::format("{}", fmt::join(names, ", "))));
    }
    contact::BoundaryCondition bc;
    bc.boundary = b.name;
    bc.kind = b.type == "dirichlet" ? contact::BoundaryCondition::Kind::dirichlet
                                    : contact::BoundaryCondition::Kind::neumann;
    for (std::size_t k = 0; k < b.components.size() && k < 3; ++k) {
      if (!b.components[k]) continue;
      if (static_cast<int>(k) >= p.block_size && bc.kind == contact::BoundaryCondition::Kind::dirichlet) {
        if (auto* d = std::get_if<double>(&*b.components[k]); d && *d == 0.0) continue;
        throw InputError(fmt::format("{}: [{}]: component {} given for a {}D problem", c.file, b.where,
                                     "xyz"[k], mesh.dim));
      }
      try {
        bc.value[k] = to_expression(*b.components[k]);
      } catch (const std::exception& e) {
        throw InputError(fmt::format("{}: [{}]: {}", c.file, b.where, e.what()));
      }
    }
    p.conditions.push_back(std::move(bc));
  }
  try {
    for (std::size_t k = 0; k < c.body_force.size() && k < 3; ++k) p.body_force[k] = to_expression(c.body_force[k]);
    p.source = to_expression(c.source);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: [load]: {}", c.file, e.what()));
  }
  return p;
}

/// Time of one product with A (best of a few, so that a noisy machine does
/// not inflate it).
double time_matvec(const solver::Matrix& A) {
  solver::Vector x = solver::Vector::Ones(A.cols()), y(A.rows());
  double best = 1e300;
  for (int k = 0; k < 5; ++k) {
    auto t0 = Clock::now();
    y.noalias() = A * x;
    best = std::min(best, seconds_since(t0));
    x[0] += 1e-3 * y[0];  // keep the product from being optimised away
  }
  return best;
}

void print_row(const solver::IterationRecord& r, const char* what, bool constrained) {
  if (constrained) {
    if (r.iteration == 0)
      std::printf("   iter   %-14s rate    %-20s active  changes\n   ----   ------------   -----   %-20s ------  -------\n",
                  what, "energy", "--------------------");
    std::printf("   %4d   %12.6e   %5.3f   %20.12e %6ld  %7ld\n", r.iteration, r.norm, r.rate, r.energy, r.active,
                r.active_changes);
  } else {
    if (r.iteration == 0) std::printf("   iter   %-14s rate\n   ----   %-14s -----\n", what, "------------");
    std::printf("   %4d   %12.6e   %5.3f\n", r.iteration, r.norm, r.rate);
  }
  std::fflush(stdout);
}

/// The pairs of bodies joined by glued [[contact.pair]]s (for the rigid-mode
/// check); names that do not resolve are reported later by the pair setup.
std::vector<std::pair<int, int>> glued_bodies(const RunConfig& cfg, const grid::Mesh& mesh) {
  std::vector<std::pair<int, int>> out;
  if (mesh.node_body.size() != mesh.nodes.size()) return out;
  for (const auto& pin : cfg.contact.pairs) {
    if (pin.type != "glued") continue;
    try {
      const transfer::Surface s = transfer::make_surface(mesh, {pin.slave});
      const transfer::Surface m = transfer::make_surface(mesh, {pin.master});
      if (!s.mesh_node.empty() && !m.mesh_node.empty())
        out.emplace_back(mesh.node_body[s.mesh_node[0]], mesh.node_body[m.mesh_node[0]]);
    } catch (const std::exception&) {
    }
  }
  return out;
}

}  // namespace

int run_command(const RunOptions& options, Json* report_out) {
  const auto t_start = Clock::now();
  const RunConfig cfg = read_run_config(options.parameter_file, options.overrides);
  const bool verbose = cfg.solver.verbose && !options.quiet;

  grid::LoadedMesh loaded = load_run_mesh(cfg);
  check_ambiguous_names(cfg, loaded.mesh);
  const ProblemData data = resolve_problem(cfg, loaded.mesh, body_materials(cfg, loaded.mesh));
  const int d = data.block_size;
  const int dim = loaded.mesh.dim;
  const bool elastic = cfg.problem == "elasticity" || cfg.problem == "signorini";
  const auto obstacle = make_obstacle(cfg);
  std::optional<ConstrainedLevel> last_constrained;

  auto t0 = Clock::now();
  const grid::GridHierarchy hierarchy(std::move(loaded.mesh), cfg.levels, loaded.projector.get(),
                                      cfg.tet_refinement == "bey" ? grid::TetRefinement::bey
                                                                  : grid::TetRefinement::shortest_diagonal);
  const double t_refine = seconds_since(t0);
  if (!options.quiet)
    std::printf("contactmg: %s, %dD %s, %d levels, finest %d nodes (refinement %.2f s)\n", cfg.problem.c_str(), dim,
                grid::name(hierarchy.finest().cell_type), hierarchy.n_levels(), hierarchy.finest().n_nodes(), t_refine);

  std::vector<int> solve_levels;
  if (cfg.solver.levels == "all" && hierarchy.n_levels() > 1)
    for (int l = std::min(cfg.solver.first_level, hierarchy.n_levels() - 1); l < hierarchy.n_levels(); ++l)
      solve_levels.push_back(l);
  else
    solve_levels.push_back(hierarchy.n_levels() - 1);

  Json report = Json::object();
  report["parameters"] = cfg.file;
  report["problem"] = cfg.problem;
  report["dimension"] = dim;
  report["mesh"] = cfg.mesh_file;
  report["cell_type"] = grid::name(hierarchy.finest().cell_type);
  if (!hierarchy.finest().bodies.empty()) {
    // Sizes on the finest solved level, the one the results belong to.
    const grid::Mesh& m = hierarchy.level(solve_levels.back());
    report["bodies"] = Json::array();
    for (int b = 0; b < m.n_bodies(); ++b) {
      const grid::BodyPart part = grid::body_part(m, b);
      Json bj = Json::object();
      bj["name"] = m.bodies[b].name;
      bj["file"] = m.bodies[b].source;
      bj["nodes"] = static_cast<long>(part.nodes.size());
      bj["cells"] = static_cast<long>(part.cells.size());
      report["bodies"].push_back(std::move(bj));
    }
  }
  report["levels"] = Json::array();

  bool all_converged = true;
  std::map<int, solver::Vector> references, solutions;
  if (!options.reference_in.empty()) references = read_solutions(options.reference_in);
  solver::Vector previous;  // solution on the previous solved level (nested iteration)
  int previous_level = -1;
  solver::Vector x;
  contact::LinearSystem sys;
  double energy = 0.0;

  for (int level : solve_levels) {
    const grid::Mesh& mesh = hierarchy.level(level);
    Json lj = Json::object();
    lj["level"] = level;

    t0 = Clock::now();
    try {
      sys = elastic ? contact::assemble_elasticity(mesh, data.elastic, data.body_force, data.conditions)
                : contact::assemble_laplace(mesh, data.conductivity, data.source, data.conditions);
      contact::check_rigid_modes_fixed(mesh, sys.fixed, d, glued_bodies(cfg, mesh));
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: {}", cfg.file, e.what()));
    }
    const double t_assembly = seconds_since(t0);
    const long n = sys.A.rows();
    lj["dofs"] = n;
    lj["nonzeros"] = static_cast<long>(sys.A.nonZeros());
    lj["solver"] = cfg.solver.type;
    if (!options.quiet)
      std::printf("level %d: %ld dofs, %ld nonzeros, assembly %.3f s\n", level, n, static_cast<long>(sys.A.nonZeros()),
                  t_assembly);

    // Initial guess: Dirichlet values, or the prolongated coarser solution.
    x = sys.dirichlet_values;
    if (cfg.solver.nested && previous_level >= 0) {
      solver::Vector v = previous;
      for (int k = previous_level + 1; k <= level; ++k) {
        solver::Vector w = solver::expand_blocks(hierarchy.prolongation(k), d) * v;
        v.swap(w);
      }
      for (long i = 0; i < n; ++i)
        if (!sys.fixed[i]) x[i] = v[i];
    }

    const double t_matvec = time_matvec(sys.A);
    solver::SolveResult result;
    double t_setup = 0.0, t_solve = 0.0;
    const int print_every = 1;
    auto printer = [&](const solver::IterationRecord& r) {
      if (verbose && r.iteration % print_every == 0)
        print_row(r, cfg.solver.type == "mg-cg" ? "rel. residual" : "energy corr.", cfg.constrained());
    };

    if (cfg.constrained()) {
      const solver::Vector* start = cfg.solver.nested && previous_level >= 0 ? &x : nullptr;
      const solver::Vector* ref = references.count(level) ? &references[level] : nullptr;
      ConstrainedLevel cl = solve_constrained_level(cfg, hierarchy, level, sys, obstacle.get(), start, ref, printer);
      if (ref) lj["reference_error"] = cl.reference_error;
      result = cl.result;
      t_setup = cl.t_setup;
      t_solve = cl.t_solve;
      x = cl.x;
      lj["active_dofs"] = cl.n_active;
      if (!cfg.contact.pairs.empty()) {
        lj["time_mortar"] = cl.t_mortar;
        lj["time_mortar_coupling"] = cl.t_mortar_coupling;
        if (verbose)
          for (const auto& m : cl.mortar_summaries) std::printf("contactmg: %s\n", m.c_str());
        // The matrix the solver saw (Tᵀ A T, rotated): the mortar fill-in.
        lj["solver_nonzeros"] = static_cast<long>(sys.A.nonZeros());
      }
      lj["energy_increases"] = cl.result.energy_increases;
      if (cl.linear_reference) {
        Json& lr = lj["linear_reference"];
        lr["iterations"] = cl.linear_reference->iterations;
        lr["converged"] = cl.linear_reference->converged;
        lr["rate"] = cl.linear_reference->rate;
        lr["setup"] = cl.linear_reference_setup_seconds;
        lr["solve"] = cl.linear_reference_seconds;
        lr["energy"] = cl.linear_reference_energy;
        if (!options.quiet)
          std::printf("level %d: without contact, linear multigrid: %d iterations (rate %.3f), solve %.3f s\n", level,
                      cl.linear_reference->iterations, cl.linear_reference->rate, cl.linear_reference_seconds);
      }
      if (!cl.tnnmg_phase_seconds.empty()) {
        Json& ph = lj["tnnmg_phases"];
        ph["smoothing"] = cl.tnnmg_phase_seconds[0];
        ph["linear_cycle"] = cl.tnnmg_phase_seconds[1];
        ph["truncation"] = cl.tnnmg_phase_seconds[2];
        ph["line_search"] = cl.tnnmg_phase_seconds[3];
      }
      if (cl.contact) {
        lj["contact_nodes"] = cl.contact->n_contact_nodes;
        lj["active_nodes"] = cl.contact->n_active;
        lj["max_pressure"] = cl.contact->max_pressure;
        lj["contact_radius"] = cl.contact->contact_radius;
      }
      last_constrained = std::move(cl);
    } else if (cfg.solver.type == "direct") {
      t0 = Clock::now();
      solver::DirectSolver direct;
      if (!direct.compute(sys.A))
        throw InputError(fmt::format("{}: the direct solver failed: {}", cfg.file, direct.error()));
      t_setup = seconds_since(t0);
      t0 = Clock::now();
      direct.solve(sys.b, x);
      t_solve = seconds_since(t0);
      result.converged = true;
      result.iterations = 1;
      result.reason = "direct solve";
    } else {
      solver::MultigridOptions mo;
      mo.pre_smoothing = cfg.solver.pre_smoothing;
      mo.post_smoothing = cfg.solver.post_smoothing;
      mo.cycle_gamma = cfg.solver.cycle == "W" ? 2 : 1;
      mo.smoother = cfg.solver.smoother == "forward"    ? solver::SweepDirection::forward
                    : cfg.solver.smoother == "backward" ? solver::SweepDirection::backward
                                                        : solver::SweepDirection::symmetric;
      mo.block_size = d;
      std::vector<solver::Matrix> prolongations;
      for (int k = 1; k <= level; ++k) prolongations.push_back(solver::expand_blocks(hierarchy.prolongation(k), d));
      t0 = Clock::now();
      solver::LinearMultigrid mg(sys.A, sys.fixed, std::move(prolongations), mo);
      t_setup = seconds_since(t0);
      t0 = Clock::now();
      if (cfg.solver.type == "mg") {
        solver::LinearMultigridStep step(mg, sys.b);
        solver::EnergyNorm norm(sys.A);
        solver::LoopOptions lo;
        lo.max_iterations = cfg.solver.max_iterations;
        lo.tolerance = cfg.solver.tolerance;
        lo.on_iteration = printer;
        result = solver::solve_loop(step, x, norm, lo);
      } else {
        solver::MatrixOperator op(sys.A);
        solver::CgOptions co;
        co.max_iterations = cfg.solver.max_iterations;
        co.tolerance = cfg.solver.tolerance;
        co.on_iteration = printer;
        result = solver::pcg(op, sys.b, x, &mg, co);
      }
      t_solve = seconds_since(t0);
    }
    if (!cfg.constrained() && references.count(level)) {
      const solver::Vector& ref = references[level];
      if (ref.size() == x.size()) {
        const solver::Vector e = x - ref;
        const double rn = std::sqrt(std::max(ref.dot(sys.A * ref), 0.0));
        lj["reference_error"] = std::sqrt(std::max(e.dot(sys.A * e), 0.0)) / (rn > 0 ? rn : 1.0);
      }
    }
    if (!options.solutions_out.empty()) solutions[level] = x;
    energy = cfg.constrained() ? last_constrained->energy : 0.5 * x.dot(sys.A * x) - sys.b.dot(x) + sys.energy_offset;
    all_converged = all_converged && result.converged;
    if (!options.quiet)
      std::printf("level %d: %s %s after %d iterations (rate %.3f), setup %.3f s, solve %.3f s, matvec %.4f s, "
                  "energy %.10e\n",
                  level, cfg.solver.type.c_str(), result.converged ? "converged" : "DID NOT CONVERGE",
                  result.iterations, result.rate, t_setup, t_solve, t_matvec, energy);
    if (!result.converged) std::fprintf(stderr, "contactmg: level %d: %s\n", level, result.reason.c_str());

    lj["iterations"] = result.iterations;
    lj["converged"] = result.converged;
    lj["reason"] = result.reason;
    lj["rate"] = result.rate;
    std::vector<double> hist;
    for (const auto& r : result.history) hist.push_back(r.norm);
    lj["history"] = Json(hist);
    std::vector<double> err_hist, active_hist, inner_hist;
    for (const auto& r : result.history) {
      if (r.error >= 0) err_hist.push_back(r.error);
      if (r.active >= 0) active_hist.push_back(static_cast<double>(r.active));
      if (r.inner_iterations >= 0) inner_hist.push_back(static_cast<double>(r.inner_iterations));
    }
    if (!err_hist.empty()) lj["error_history"] = Json(err_hist);
    if (!active_hist.empty()) lj["active_history"] = Json(active_hist);
    if (!inner_hist.empty()) {
      lj["inner_history"] = Json(inner_hist);
      double total = 0;
      for (double v : inner_hist) total += v;
      lj["inner_iterations"] = total;
    }
    Json& tj = lj["time"];
    tj["assembly"] = t_assembly;
    tj["setup"] = t_setup;
    tj["solve"] = t_solve;
    tj["matvec"] = t_matvec;
    lj["energy"] = energy;
    lj["peak_memory_bytes"] = peak_memory_bytes();
    lj["matrix_memory_bytes"] =
        static_cast<long>(sys.A.nonZeros() * (sizeof(double) + sizeof(int)) + (n + 1) * sizeof(int));
    report["levels"].push_back(std::move(lj));

    if (cfg.write_output && cfg.output_per_level && level != solve_levels.back()) {
      // Written below for the finest level.
      std::vector<Field> fields;
      Field u{Field::Center::node, elastic ? "displacement" : "solution", elastic ? 3 : 1, {}};
      u.values.assign(static_cast<std::size_t>(mesh.n_nodes()) * u.components, 0.0);
      for (int i = 0; i < mesh.n_nodes(); ++i)
        for (int k = 0; k < d; ++k) u.values[i * u.components + k] = x[i * d + k];
      fields.push_back(std::move(u));
      write_xdmf(options.output_directory, fmt::format("{}_level{}", cfg.output_name, level), mesh, fields);
    }
    previous = x;
    previous_level = level;
  }

  // Output of the finest solved level.
  const grid::Mesh& mesh = hierarchy.level(solve_levels.back());
  Json result = Json::object();
  result["energy"] = energy;
  if (elastic) {
    double umax = 0;
    for (int i = 0; i < mesh.n_nodes(); ++i) {
      double s = 0;
      for (int k = 0; k < d; ++k) s += x[i * d + k] * x[i * d + k];
      umax = std::max(umax, std::sqrt(s));
    }
    result["max_displacement"] = umax;
  } else {
    result["max_solution"] = x.maxCoeff();
    result["min_solution"] = x.minCoeff();
  }
  if (!cfg.exact_solution.empty()) {
    // Verification against an exact solution: max nodal error relative to
    // the max exact value; for elasticity also the spread of the cell
    // stresses (0 for a constant stress state: the patch test).
    std::vector<contact::Expression> ex;
    try {
      for (const auto& e : cfg.exact_solution) ex.push_back(to_expression(e));
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: [verification]: {}", cfg.file, e.what()));
    }
    double err = 0, ref = 0;
    for (int i = 0; i < mesh.n_nodes(); ++i)
      for (int k = 0; k < d && k < static_cast<int>(ex.size()); ++k) {
        const auto& p = mesh.nodes[i];
        const double v = ex[k](p[0], p[1], p[2]);
        err = std::max(err, std::fabs(x[i * d + k] - v));
        ref = std::max(ref, std::fabs(v));
      }
    Json& vj = result["verification"];
    auto exact_value = [&](const grid::Point& p) {
      std::array<double, 3> v{0, 0, 0};
      for (std::size_t k = 0; k < ex.size() && k < 3; ++k) v[k] = ex[k](p[0], p[1], p[2]);
      return v;
    };
    vj["l2_error"] = contact::l2_error(mesh, x, d, exact_value);
    if (!cfg.exact_gradient.empty()) {
      std::vector<contact::Expression> gx;
      try {
        for (const auto& e : cfg.exact_gradient) gx.push_back(to_expression(e));
      } catch (const std::exception& e) {
        throw InputError(fmt::format("{}: [verification]: {}", cfg.file, e.what()));
      }
      if (static_cast<int>(gx.size()) != d * dim)
        throw InputError(fmt::format("{}: [verification]: gradient needs {} entries (row-major du_i/dx_j), got {}",
                                     cfg.file, d * dim, gx.size()));
      auto exact_grad = [&](const grid::Point& p) {
        std::array<double, 9> g{};
        for (int i = 0; i < d; ++i)
          for (int j = 0; j < dim; ++j) g[3 * i + j] = gx[i * dim + j](p[0], p[1], p[2]);
        return g;
      };
      vj["energy_error"] = elastic ? contact::energy_error(mesh, data.elastic, x, exact_grad)
                                   : contact::h1_seminorm_error(mesh, x, d, exact_grad);
    }
    vj["max_nodal_error"] = err;
    vj["relative_nodal_error"] = ref > 0 ? err / ref : err;
    if (elastic) {
      const auto stress = contact::cell_stress(mesh, data.elastic, x);
      double spread = 0, scale = 0;
      for (int k = 0; k < 6; ++k) scale = std::max(scale, std::fabs(stress[0][k]));
      for (int c = 0; c < mesh.n_cells(); ++c)
        for (int k = 0; k < 6; ++k) spread = std::max(spread, std::fabs(stress[c][k] - stress[0][k]));
      vj["relative_stress_spread"] = scale > 0 ? spread / scale : spread;
    }
  }
  if (cfg.write_output) {
    std::vector<Field> fields;
    if (elastic) {
      Field u{Field::Center::node, "displacement", 3, {}};
      u.values.assign(static_cast<std::size_t>(mesh.n_nodes()) * 3, 0.0);
      for (int i = 0; i < mesh.n_nodes(); ++i)
        for (int k = 0; k < d; ++k) u.values[i * 3 + k] = x[i * d + k];
      fields.push_back(std::move(u));
      const auto stress = contact::cell_stress(mesh, data.elastic, x);
      Field s{Field::Center::cell, "stress", 6, {}};
      s.values.resize(static_cast<std::size_t>(mesh.n_cells()) * 6);
      Field vm{Field::Center::cell, "von_mises", 1, {}};
      vm.values.resize(mesh.n_cells());
      double vm_max = 0;
      for (int c = 0; c < mesh.n_cells(); ++c) {
        for (int k = 0; k < 6; ++k) s.values[c * 6 + k] = stress[c][k];
        vm.values[c] = contact::von_mises(stress[c]);
        vm_max = std::max(vm_max, vm.values[c]);
      }
      result["max_von_mises"] = vm_max;
      fields.push_back(std::move(s));
      fields.push_back(std::move(vm));
    } else {
      Field u{Field::Center::node, "solution", 1, {}};
      u.values.assign(x.data(), x.data() + x.size());
      fields.push_back(std::move(u));
    }
    if (last_constrained && last_constrained->contact) {
      const auto& cs = *last_constrained->contact;
      Field pr{Field::Center::node, "contact_pressure", 1, std::vector<double>(mesh.n_nodes(), 0.0)};
      Field gap{Field::Center::node, "contact_gap", 1, std::vector<double>(mesh.n_nodes(), 0.0)};
      Field act{Field::Center::node, "contact_active", 1, std::vector<double>(mesh.n_nodes(), 0.0)};
      for (std::size_t i = 0; i < last_constrained->contact_nodes.size(); ++i) {
        const int p = last_constrained->contact_nodes[i];
        pr.values[p] = cs.pressure[i];
        gap.values[p] = cs.gap[i];
        act.values[p] = cs.active[i];
      }
      fields.push_back(std::move(pr));
      fields.push_back(std::move(gap));
      fields.push_back(std::move(act));
    } else if (last_constrained) {
      Field act{Field::Center::node, "active", 1, std::vector<double>(mesh.n_nodes(), 0.0)};
      for (int i = 0; i < mesh.n_nodes(); ++i) act.values[i] = last_constrained->active[i];
      fields.push_back(std::move(act));
    }
    Field mat{Field::Center::cell, "material_id", 1, {}};
    mat.values.assign(mesh.cell_material.begin(), mesh.cell_material.end());
    fields.push_back(std::move(mat));
    const std::string name =
        cfg.output_per_level ? fmt::format("{}_level{}", cfg.output_name, solve_levels.back()) : cfg.output_name;
    write_xdmf(options.output_directory, name, mesh, fields);
    if (!options.quiet)
      std::printf("output: %s/%s.xdmf\n", options.output_directory.c_str(), name.c_str());
  }
  if (last_constrained) {
    result["active_dofs"] = last_constrained->n_active;
    if (last_constrained->contact) {
      const auto& cs = *last_constrained->contact;
      Json& cj = result["contact"];
      cj["contact_nodes"] = cs.n_contact_nodes;
      cj["active_nodes"] = cs.n_active;
      cj["max_pressure"] = cs.max_pressure;
      cj["contact_radius"] = cs.contact_radius;
      cj["contact_area"] = cs.contact_area;
      cj["total_force"] = Json(std::vector<double>{cs.total_force[0], cs.total_force[1], cs.total_force[2]});
    }
  }
  if (cfg.hertz && last_constrained && last_constrained->contact) {
    result["contact"]["hertz"] = hertz_report(*cfg.hertz, mesh, *last_constrained, options.quiet);
    const std::string stem =
        cfg.output_per_level ? fmt::format("{}_level{}", cfg.output_name, solve_levels.back()) : cfg.output_name;
    if (cfg.write_output && !options.quiet) print_paraview_hint(options.output_directory, stem);
  }
  report["result"] = std::move(result);
  report["converged"] = all_converged;
  report["peak_memory_bytes"] = peak_memory_bytes();
  report["time_total"] = seconds_since(t_start);
  if (!options.json_report.empty()) {
    const auto dir = std::filesystem::path(options.json_report).parent_path();
    if (!dir.empty()) std::filesystem::create_directories(dir);
    std::ofstream out(options.json_report);
    out << report.dump();
    if (!out) throw std::runtime_error("cannot write the report '" + options.json_report + "'");
  }
  if (!options.solutions_out.empty()) write_solutions(options.solutions_out, solutions);
  if (report_out) *report_out = std::move(report);
  return all_converged ? 0 : 1;
}

}  // namespace cmg::apps
