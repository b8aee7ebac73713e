#include "apps/large_deformation_run.hh"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "apps/constrained_solve.hh"
#include "apps/output_paths.hh"
#include "apps/parameters.hh"
#include "apps/plots.hh"
#include "apps/run_output.hh"
#include "apps/xdmf_writer.hh"
#include "contact/surface_obstacle.hh"
#include "solver/box_solver.hh"
#include "solver/timer.hh"

namespace cmg::apps {
namespace {

grid::Point point3(const std::vector<double>& v) { return {v.at(0), v.at(1), v.at(2)}; }

/// The triangulated surface of an .stl obstacle (null for the others).
const contact::TriangulatedSurface* obstacle_surface(const std::shared_ptr<const contact::Obstacle>& obstacle) {
  const auto* stl = dynamic_cast<const contact::TriangulatedSurfaceObstacle*>(obstacle.get());
  return stl ? &stl->surface() : nullptr;
}

/// The temporal collection of the load steps (apps/xdmf_writer.hh).
class LoadStepSeries {
 public:
  LoadStepSeries(const LoadStepFiles& files, const ProblemData& data, const contact::LargeDeformationProblem& problem,
                 const contact::TriangulatedSurface* surface)
      : data_(data), problem_(problem), surface_(surface) {
    SurfaceMesh sm;
    if (surface) sm.triangles = surface->triangles;
    series_.emplace(files.folder, files.name, problem.mesh(), files.run_id, surface ? &sm : nullptr);
  }
  void add(double t, const solver::Vector& u) {
    const contact::ContactState cs = problem_.contact_state(u, t);
    Json ignored = Json::object();
    const std::vector<Field> fields = large_deformation_fields(data_, problem_.mesh(), u, &cs, ignored);
    std::vector<grid::Point> points;
    if (surface_)
      for (const auto& x : surface_->points) points.push_back(problem_.obstacle_motion().to_current(x, t));
    series_->add_step(t, fields, points);
  }
  void finish(bool converged) { series_->finish(converged); }

 private:
  const ProblemData& data_;
  const contact::LargeDeformationProblem& problem_;
  const contact::TriangulatedSurface* surface_;
  std::optional<XdmfTimeSeries> series_;
};

/// name_load_steps.csv: one row per completed load step.
std::string load_step_csv(const contact::LargeDeformationResult& result, const contact::RigidMotion& motion) {
  std::string csv =
      "load,obstacle_dx,obstacle_dy,obstacle_dz,force_x,force_y,force_z,energy,outer_iterations,inner_iterations,"
      "rejected,active_nodes,infeasibility";
  // Per [[contact.pair]]: the force of the master body on the slave body and the touching slave nodes.
  const std::size_t n_pairs = result.steps.empty() ? 0 : result.steps.front().pair_force.size();
  for (std::size_t k = 0; k < n_pairs; ++k)
    csv += fmt::format(",pair{0}_force_x,pair{0}_force_y,pair{0}_force_z,pair{0}_touching", k);
  csv += "\n";
  for (const auto& s : result.steps) {
    const grid::Point T = motion.translation_at(s.load);
    csv += fmt::format("{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.12g},{},{},{},{},{:.3g}", s.load,
                       T[0], T[1], T[2], s.contact_force[0], s.contact_force[1], s.contact_force[2], s.energy,
                       s.outer_iterations, s.inner_iterations, s.rejected, s.active_nodes, s.infeasibility);
    for (std::size_t k = 0; k < n_pairs && k < s.pair_force.size(); ++k)
      csv += fmt::format(",{:.10g},{:.10g},{:.10g},{}", s.pair_force[k][0], s.pair_force[k][1], s.pair_force[k][2],
                         s.pair_touching[k]);
    csv += "\n";
  }
  return csv;
}

}  // namespace

LargeDeformationLevel run_large_deformation_level(const RunConfig& cfg, const ProblemData& data,
                                                  const grid::GridHierarchy& hierarchy, int level,
                                                  const std::shared_ptr<const contact::Obstacle>& obstacle, bool quiet,
                                                  const CheckpointPaths& checkpoints, const LoadStepFiles* files,
                                                  Json& lj) {
  LargeDeformationLevel out;
  // The inner box solver: the file's if it is one (signorini), else TNNMG
  // (elasticity: the trust-region model is box-constrained even without contact).
  out.inner_solver = solver::is_box_solver(cfg.solver.type) ? cfg.solver.type : "tnnmg";
  contact::LargeDeformationOptions o;
  o.load_steps = cfg.load_steps;
  o.predictor = cfg.load_predictor;
  o.obstacle_curvature = cfg.solver.obstacle_curvature;
  o.projection_derivative = cfg.solver.projection_derivative;
  o.pair_curvature = cfg.solver.pair_curvature;
  o.outer = cfg.solver.outer == "newton" ? contact::OuterLoop::newton : contact::OuterLoop::trust_region;
  o.max_outer = cfg.solver.max_iterations;
  o.inner_solver = out.inner_solver;
  o.inner = box_solver_options(cfg.solver);
  if (!cfg.solver.discretization_stop) o.tolerance = cfg.solver.tolerance;
  const auto t0 = solver::Clock::now();
  try {
    contact::LargeDeformationProblem problem(hierarchy, level, data.hyperelastic_materials, data.conditions,
                                             data.body_force);
    if (obstacle) {
      const auto& ob = cfg.obstacle;
      contact::RigidMotion motion;
      motion.translation = point3(ob.translation);
      motion.axis = point3(ob.rotation_axis);
      motion.angle = ob.rotation_angle * M_PI / 180.0;
      motion.centre = point3(ob.rotation_centre);
      for (std::size_t k = 0; k + 3 < ob.path.size(); k += 4)
        motion.path.push_back({ob.path[k], ob.path[k + 1], ob.path[k + 2], ob.path[k + 3]});
      problem.set_obstacle(obstacle, cfg.contact.boundaries, motion, cfg.contact.search_distance,
                           ob.allow_initial_penetration);
    }
    if (!cfg.contact.pairs.empty()) {
      std::vector<contact::PairOptions> pairs;
      for (const auto& pin : cfg.contact.pairs) pairs.push_back(pair_options(pin));
      try {
        problem.set_pairs(std::move(pairs));
      } catch (const contact::ProblemDataError& e) {
        rethrow_with_key(cfg, e);
      }
    }
    const long dofs = static_cast<long>(hierarchy.level(level).n_nodes()) * hierarchy.level(level).dim;
    const std::string config = config_file_text(cfg);
    std::optional<contact::LoadPathState> resume;
    if (!checkpoints.restart_dir.empty()) {
      resume = read_checkpoint(checkpoints.restart_dir, level, config, dofs);
      if (!quiet)
        std::printf("  resumed from %s at load %.4f (%zu load steps done)\n",
                    checkpoint_file(checkpoints.restart_dir, level).c_str(), resume->done, resume->steps.size());
    }
    std::optional<LoadStepSeries> series;
    if (files) {
      series.emplace(*files, data, problem, obstacle_surface(obstacle));
      series->add(resume ? resume->done : 0.0, resume ? resume->u : solver::Vector::Zero(dofs));
    }
    const contact::LoadStepObserver observer = [&](const contact::LoadPathState& s) {
      if (!checkpoints.write_dir.empty()) write_checkpoint(checkpoints.write_dir, level, config, s);
      if (series) series->add(s.done, s.u);
    };
    try {
      out.result = problem.solve(o, observer, resume ? &*resume : nullptr);
    } catch (const contact::ProblemDataError& e) {  // nodes beyond the search distance inside the obstacle
      rethrow_with_key(cfg, e);
    }
    out.resumed_at = resume ? resume->done : 0.0;
    const double t_last = out.result.steps.empty() ? out.resumed_at : out.result.steps.back().load;
    if (out.result.u.allFinite()) out.contact = problem.contact_state(out.result.u, t_last);
    if (series) {
      series->finish(out.result.converged);
      out.files = {files->name + ".xdmf", files->name + ".h5"};
      const std::string csv = files->name + "_load_steps.csv";
      write_text_file((std::filesystem::path(files->folder) / csv).string(),
                      load_step_csv(out.result, problem.obstacle_motion()));
      out.files.push_back(csv);
      const std::string png = files->name + "_force.png";
      if (plot_load_steps(files->folder, csv, png)) out.files.push_back(png);
    }
  } catch (const InputError&) {
    throw;  // already names the file and the key
  } catch (const std::invalid_argument& e) {
    throw InputError(fmt::format("{}: {}", cfg.file, e.what()));
  } catch (const std::runtime_error& e) {
    throw InputError(fmt::format("{}: {}", cfg.file, e.what()));
  }
  out.seconds = solver::seconds_since(t0);
  Json& ld = lj["large_deformation"];
  ld["inner_solver"] = out.inner_solver;
  ld["outer"] = cfg.solver.outer;
  ld["resumed_at"] = out.resumed_at;
  ld["converged"] = out.result.converged;
  ld["reason"] = out.result.reason;
  long rejected = 0;
  for (const auto& h : out.result.history) rejected += h.accepted ? 0 : 1;
  double model = 0.0, inner = 0.0, setup = 0.0, queries = 0.0, steps_total = 0.0, mortar = 0.0, transform = 0.0;
  for (const auto& h : out.result.history) {
    model += h.model_seconds, inner += h.inner_seconds, setup += h.inner_setup_seconds;
    queries += h.obstacle_seconds, steps_total += h.seconds;
    mortar += h.mortar_seconds, transform += h.mortar_transform_seconds;
  }
  Json phases = Json::object();  // the outer steps' wall time by part (the rest: trial energy, bookkeeping)
  phases["outer_steps"] = steps_total;
  phases["model"] = model;
  phases["inner_solve"] = inner;
  phases["inner_setup"] = setup;
  phases["obstacle_queries"] = queries;
  phases["mortar_couplings"] = mortar;     // re-evaluated at every trial state
  phases["mortar_transform"] = transform;  // T^T H T, the finest prolongation, the frames
  ld["phases"] = phases;
  ld["outer_iterations"] = static_cast<long>(out.result.history.size());
  ld["rejected_steps"] = rejected;
  Json steps = Json::array();
  for (std::size_t k = 0; k < out.result.steps.size(); ++k) {
    const auto& s = out.result.steps[k];
    Json sj = Json::object();
    sj["load"] = s.load;
    sj["outer_iterations"] = s.outer_iterations;
    sj["inner_iterations"] = s.inner_iterations;
    sj["rejected"] = s.rejected;
    sj["halvings_before"] = s.halvings_before;
    sj["energy"] = s.energy;
    sj["infeasibility"] = s.infeasibility;
    sj["radius"] = s.radius;
    Json force = Json::array();
    for (int i = 0; i < 3; ++i) force.push_back(s.contact_force[i]);
    sj["contact_force"] = force;
    sj["active_nodes"] = s.active_nodes;
    if (!s.pair_force.empty()) {
      Json pf = Json::array(), touching = Json::array();
      for (std::size_t k = 0; k < s.pair_force.size(); ++k) {
        Json f = Json::array();
        for (int i = 0; i < 3; ++i) f.push_back(s.pair_force[k][i]);
        pf.push_back(f);
        touching.push_back(s.pair_touching[k]);
      }
      sj["pair_force"] = pf;  // of the master body on the slave body, per [[contact.pair]]
      sj["pair_touching_nodes"] = touching;
    }
    Json warnings = Json::array();
    for (const auto& w : s.warnings) warnings.push_back(w);
    sj["warnings"] = warnings;
    steps.push_back(sj);
    if (!quiet)
      for (const auto& w : s.warnings) std::printf("  warning at load %.4f: %s\n", s.load, w.c_str());
    if (!quiet) {
      std::string contact = fmt::format("force ({:.6g}, {:.6g}, {:.6g}), {} active nodes", s.contact_force[0],
                                        s.contact_force[1], s.contact_force[2], s.active_nodes);
      if (!s.pair_force.empty()) {  // the pairs' forces instead of the (absent or idle) obstacle's
        contact.clear();
        for (std::size_t k = 0; k < s.pair_force.size(); ++k)
          contact += fmt::format("{}pair {} force ({:.6g}, {:.6g}, {:.6g}), {} touching", k ? "; " : "", k,
                                 s.pair_force[k][0], s.pair_force[k][1], s.pair_force[k][2], s.pair_touching[k]);
      }
      std::printf("  load %.4f: %2d outer (%d rejected), %4d inner %s iterations, energy %.10e, %s\n", s.load,
                  s.outer_iterations, s.rejected, s.inner_iterations, out.inner_solver.c_str(), s.energy,
                  contact.c_str());
    }
  }
  ld["load_steps"] = steps;
  Json history = Json::array();  // every outer iteration, failed load steps included
  for (const auto& h : out.result.history) {
    Json hj = Json::object();
    hj["load"] = h.load;
    hj["iteration"] = h.iteration;
    hj["radius"] = h.radius;
    hj["shift"] = h.shift;
    hj["predicted"] = h.predicted;
    hj["rho"] = h.rho;
    hj["energy"] = h.energy;
    hj["infeasibility"] = h.infeasibility;
    hj["step"] = h.step_norm;
    hj["inner_iterations"] = h.inner_iterations;
    hj["inner_converged"] = h.inner_converged;
    hj["pair_curvature"] = h.pair_curvature;
    hj["discarded_inner_iterations"] = h.discarded_inner_iterations;
    hj["accepted"] = h.accepted;
    hj["note"] = h.note;
    hj["seconds"] = h.seconds;
    hj["model_seconds"] = h.model_seconds;
    hj["inner_seconds"] = h.inner_seconds;
    hj["inner_setup_seconds"] = h.inner_setup_seconds;
    hj["obstacle_seconds"] = h.obstacle_seconds;
    hj["mortar_seconds"] = h.mortar_seconds;
    hj["mortar_transform_seconds"] = h.mortar_transform_seconds;
    history.push_back(hj);
  }
  ld["history"] = history;
  return out;
}

}  // namespace cmg::apps
