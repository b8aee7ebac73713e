// `contactmg run PARAMS.toml`: read the parameters, build the grid
// hierarchy, assemble and solve on the requested levels, write the HDF5/XDMF
// output and the JSON report. Returns the process exit status: 0 converged,
// 1 a solver did not converge (the report says which, with its history).
// Input errors throw InputError (main turns them into status 2).
#pragma once

#include <string>
#include <vector>

namespace cmg::apps {

struct RunOptions {
  std::string parameter_file;
  std::vector<std::string> overrides;  ///< --set section.key=value
  std::string json_report;             ///< --json, empty: none
  std::string output_directory = "out";
  bool quiet = false;
  std::string reference_in;          ///< solutions per level to measure against (solution_file.hh)
  std::string solutions_out;         ///< write the solutions per level here
  bool print_config = false;         ///< --print-config: print the effective configuration to stdout, do not solve
  std::string max_memory;            ///< --max-memory (resource_limits.hh); empty: 3/4 of the machine's memory
  std::string checkpoint_directory;  ///< --checkpoint: large deformation, after every load step (checkpoint.hh)
  std::string restart_directory;     ///< --restart: resume a large-deformation run from its checkpoint
};

class Json;

/// Runs the problem; if `report` is given, the JSON report is also returned there.
/// With print_config, only prints the configuration (run_config.hh) and returns 0.
int run_command(const RunOptions& options, Json* report = nullptr);

}  // namespace cmg::apps
