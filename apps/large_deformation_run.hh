// One level of a large-deformation run (a material model other than
// linear): the parameter file mapped onto contact::LargeDeformationProblem,
// the load steps solved, and their figures for the report and the table.
#pragma once

#include <memory>

#include "apps/checkpoint.hh"
#include "apps/json.hh"
#include "apps/problem_data.hh"
#include "apps/run_config.hh"
#include "contact/large_deformation.hh"
#include "contact/obstacle.hh"
#include "grid/grid_hierarchy.hh"

namespace cmg::apps {

struct LargeDeformationLevel {
  contact::LargeDeformationResult result;
  double seconds = 0.0;     ///< all load steps
  double resumed_at = 0.0;  ///< the load the run was resumed from (0: from the start)
  std::string inner_solver;
};

/// Solves the load steps on `level` and writes the level's report entries
/// into lj ("large_deformation": per load step load, outer and inner
/// iterations, rejected steps, energy, infeasibility, trust-region radius,
/// contact force and active nodes). Prints one line per load step unless
/// quiet. Writes a checkpoint after every load step and resumes from one
/// (apps/checkpoint.hh) where `checkpoints` says so. Throws InputError for
/// problem data the loop cannot take and for a checkpoint that does not match.
LargeDeformationLevel run_large_deformation_level(const RunConfig& cfg, const ProblemData& data,
                                                  const grid::GridHierarchy& hierarchy, int level,
                                                  const std::shared_ptr<const contact::Obstacle>& obstacle, bool quiet,
                                                  const CheckpointPaths& checkpoints, Json& lj);

}  // namespace cmg::apps
