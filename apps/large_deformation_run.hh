// One level of a large-deformation run (a material model other than
// linear): the parameter file mapped onto contact::LargeDeformationProblem,
// the load steps solved, and their figures for the report and the table.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/checkpoint.hh"
#include "apps/json.hh"
#include "apps/problem_data.hh"
#include "apps/run_config.hh"
#include "contact/large_deformation.hh"
#include "contact/obstacle.hh"
#include "grid/grid_hierarchy.hh"

namespace cmg::apps {

/// Where a level's load-step files go: `folder` (the output set's run
/// folder) gets name.xdmf/.h5 (a temporal collection: the start state and
/// every completed load step with displacement, Cauchy stress, von Mises,
/// contact pressure, gap and active flags, and the moved obstacle surface
/// of an .stl obstacle), name_load_steps.csv (load, obstacle displacement,
/// contact force, energy, iterations per step) and name_force.png (the
/// force–displacement curve, by scripts/plot_load_steps.py).
struct LoadStepFiles {
  std::string folder, name, run_id;
};

struct LargeDeformationLevel {
  contact::LargeDeformationResult result;
  std::optional<contact::ContactState> contact;  ///< at the last converged state
  std::vector<std::string> files;                ///< written into LoadStepFiles::folder
  double seconds = 0.0;                          ///< all load steps
  double resumed_at = 0.0;                       ///< the load the run was resumed from (0: from the start)
  std::string inner_solver;
};

/// Solves the load steps on `level` and writes the level's report entries
/// into lj ("large_deformation": per load step load, outer and inner
/// iterations, rejected steps, energy, infeasibility, trust-region radius,
/// contact force and active nodes). Prints one line per load step unless
/// quiet. Writes a checkpoint after every load step and resumes from one
/// (apps/checkpoint.hh) where `checkpoints` says so, and the load-step
/// files where `files` is given. Throws InputError for problem data the
/// loop cannot take and for a checkpoint that does not match.
LargeDeformationLevel run_large_deformation_level(const RunConfig& cfg, const ProblemData& data,
                                                  const grid::GridHierarchy& hierarchy, int level,
                                                  const std::shared_ptr<const contact::Obstacle>& obstacle, bool quiet,
                                                  const CheckpointPaths& checkpoints, const LoadStepFiles* files,
                                                  Json& lj);

}  // namespace cmg::apps
