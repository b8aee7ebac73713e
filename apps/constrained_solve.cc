#include "apps/constrained_solve.hh"

#include <fmt/format.h>

#include <cstdio>

#include "apps/parameters.hh"
#include "solver/timer.hh"

namespace cmg::apps {
namespace {

grid::Point point3(const std::vector<double>& v) {
  grid::Point p{0, 0, 0};
  for (std::size_t k = 0; k < v.size() && k < 3; ++k) p[k] = v[k];
  return p;
}

/// The key of the parameter file a part of the problem comes from.
std::string key_of(const RunConfig& cfg, contact::ProblemPart part, int index) {
  switch (part) {
    case contact::ProblemPart::pair:
      return index >= 0 && index < static_cast<int>(cfg.contact.pairs.size()) ? cfg.contact.pairs[index].where
                                                                              : "contact.pair";
    case contact::ProblemPart::obstacle:
    case contact::ProblemPart::pairs:
      return "contact";
    case contact::ProblemPart::bounds:
      return "obstacle";
    case contact::ProblemPart::data:
      break;
  }
  return "";
}

void print_warnings(const RunConfig& cfg, const std::vector<contact::ProblemWarning>& warnings) {
  for (const auto& w : warnings) {
    const std::string key = w.part == contact::ProblemPart::pair ? key_of(cfg, w.part, w.index) : "";
    std::fprintf(stderr, "contactmg: warning: %s%s\n", key.empty() ? "" : fmt::format("[{}]: ", key).c_str(),
                 w.message.c_str());
  }
}

solver::MultigridOptions linear_options(const SolverInput& s) {
  solver::MultigridOptions m;
  m.pre_smoothing = s.pre_smoothing;
  m.post_smoothing = s.post_smoothing;
  m.cycle_gamma = s.cycle == "W" ? 2 : 1;
  m.algebraic.max_coarsest_dofs = s.coarsest_dofs;
  return m;
}

/// [contact] / [[contact.pair]] / [obstacle] onto the problem.
void add_constraints(const RunConfig& cfg, contact::ContactProblem& cp,
                     const std::shared_ptr<const contact::Obstacle>& obstacle) {
  if (cfg.problem == "signorini") {
    for (const auto& pin : cfg.contact.pairs) cp.add_pair(pair_options(pin));
    if (obstacle) {
      contact::ObstacleContactOptions oc;
      oc.boundaries = cfg.contact.boundaries;
      oc.signorini.search_distance = cfg.contact.search_distance;
      oc.signorini.allow_initial_penetration = cfg.obstacle.allow_initial_penetration;
      cp.add_obstacle(obstacle, oc);
    }
    return;
  }
  try {
    std::optional<contact::Expression> up, low;
    if (cfg.obstacle.upper) up = to_expression(*cfg.obstacle.upper);
    if (cfg.obstacle.lower) low = to_expression(*cfg.obstacle.lower);
    cp.set_bounds(std::move(low), std::move(up));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: [obstacle]: {}", cfg.file, e.what()));
  }
}

}  // namespace

[[noreturn]] void rethrow_with_key(const RunConfig& cfg, const contact::ProblemDataError& e) {
  const std::string key = key_of(cfg, e.part(), e.index());
  throw InputError(key.empty() ? fmt::format("{}: {}", cfg.file, e.message())
                               : fmt::format("{}: [{}]: {}", cfg.file, key, e.message()));
}

contact::PairOptions pair_options(const PairInput& pin) {
  contact::PairOptions po;
  po.slave = pin.slave;
  po.master = pin.master;
  po.glued = pin.type == "glued";
  po.mortar.basis = pin.basis == "standard" ? transfer::MultiplierBasis::standard : transfer::MultiplierBasis::dual;
  po.mortar.boundary =
      pin.crosspoints == "remove" ? transfer::SurfaceBoundary::remove : transfer::SurfaceBoundary::keep;
  po.mortar.search_distance = pin.search_distance;
  return po;
}

std::shared_ptr<const contact::Obstacle> make_obstacle(const RunConfig& cfg) {
  if (cfg.problem != "signorini" || !cfg.has_obstacle()) return nullptr;
  const auto& o = cfg.obstacle;
  contact::ObstacleSpec spec;
  spec.type = o.type;
  spec.point = point3(o.point);
  spec.normal = point3(o.normal);
  spec.centre = point3(o.centre);
  spec.axis = point3(o.axis);
  spec.radius = o.radius;
  spec.distance = o.distance;
  spec.file = o.file;
  if (!o.grid_cells.empty()) {
    spec.grid_lower = point3(o.grid_lower);
    spec.grid_upper = point3(o.grid_upper);
    spec.grid_cells = {o.grid_cells[0], o.grid_cells[1], o.grid_cells[2]};
  }
  try {
    return contact::make_obstacle(spec);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: [obstacle]: {}", cfg.file, e.what()));
  }
}

solver::BoxSolverOptions box_solver_options(const SolverInput& s) {
  solver::BoxSolverOptions o;
  o.tnnmg.linear = linear_options(s);
  o.tnnmg.pre_smoothing = s.nonlinear_pre_smoothing;
  o.tnnmg.post_smoothing = s.nonlinear_post_smoothing;
  o.tnnmg.linear_correction = s.linear_correction == "pcg" ? solver::TnnmgOptions::LinearCorrection::pcg
                                                           : solver::TnnmgOptions::LinearCorrection::cycles;
  o.tnnmg.linear_cycles = s.linear_steps;
  o.tnnmg.coarse_cg_steps = s.coarse_cg_steps;
  solver::TruncationUpdate update = solver::TruncationUpdate::incremental;  // (the key's choices are checked)
  for (auto u : {solver::TruncationUpdate::incremental, solver::TruncationUpdate::rank_two,
                 solver::TruncationUpdate::dirty_rows, solver::TruncationUpdate::full})
    if (s.truncation_update == solver::name(u)) update = u;
  o.tnnmg.truncation_update = o.mmg.truncation_update = o.pdas.truncation_update = update;
  o.mmg.pre_smoothing = s.pre_smoothing;
  o.mmg.post_smoothing = s.post_smoothing;
  o.pdas.c = s.pdas_c;
  o.pdas.linear = linear_options(s);
  o.pdas.linear.smoother = solver::SweepDirection::symmetric;  // a symmetric preconditioner for CG
  o.pdas.linear.post_smoothing = o.pdas.linear.pre_smoothing;
  return o;
}

bool box_solver_available(const std::string& name, std::string* why) {
  if (solver::is_box_solver(name)) return true;
  if (why) {
#ifdef CONTACTMG_HAVE_PETSC
    *why = fmt::format(
        "solver.type = \"{}\" runs in contactmg-petsc (beside contactmg; contactmg compare starts it by itself)", name);
#else
    *why = fmt::format(
        "solver.type = \"{}\": this build of ContactMG has no PETSc (libpetsc-real-dev, pkg-config PETSc, was not "
        "found when it was configured; scripts/install_deps.sh installs it)",
        name);
#endif
  }
  return false;
}

void check_solver_available(const RunConfig& cfg) {
  std::string why;
  if (cfg.constrained() && !box_solver_available(cfg.solver.type, &why))
    throw InputError(fmt::format("{}: {}", cfg.file, why));
}

ConstrainedLevel solve_constrained_level(const RunConfig& cfg, const grid::GridHierarchy& hierarchy, int level,
                                         contact::LinearSystem sys,
                                         const std::shared_ptr<const contact::Obstacle>& obstacle,
                                         const contact::Solution* previous, const solver::Vector* reference,
                                         const std::function<void(const solver::IterationRecord&)>& printer) {
  const auto t0 = solver::Clock::now();
  contact::ContactProblem cp(hierarchy, level, std::move(sys));
  ConstrainedLevel out;
  std::unique_ptr<solver::BoxSolver> box_solver;
  try {
    add_constraints(cfg, cp, obstacle);
    cp.system();
    print_warnings(cfg, cp.setup_info().warnings);
    out.t_problem = solver::seconds_since(t0);
    box_solver = cp.make_solver(cfg.solver.type, box_solver_options(cfg.solver));
  } catch (const contact::ProblemDataError& e) {
    rethrow_with_key(cfg, e);
  }
  out.setup = cp.setup_info();
  out.t_setup = solver::seconds_since(t0);
  out.solver_nonzeros = static_cast<long>(cp.system().matrix().nonZeros());

  contact::ContactSolveOptions so;
  so.max_iterations = cfg.solver.max_iterations;
  so.tolerance = cfg.solver.tolerance;
  so.discretization_stop = cfg.solver.discretization_stop;
  so.discretization_fraction = cfg.solver.discretization_fraction;
  so.on_iteration = printer;
  if (previous) so.initial = cp.prolongate(*previous);
  if (reference) {
    if (reference->size() != cp.n_dofs())
      throw InputError(fmt::format("{}: the reference solution has the wrong size", cfg.file));
    so.reference = *reference;
  }
  try {
    out.solution = cp.solve(*box_solver, so);
  } catch (const contact::ProblemDataError& e) {  // a pair that missed slave nodes (found after the solve)
    rethrow_with_key(cfg, e);
  }
  if (cfg.solver.compare_linear) out.linear_reference = cp.solve_without_constraints(linear_options(cfg.solver), so);
  return out;
}

}  // namespace cmg::apps
