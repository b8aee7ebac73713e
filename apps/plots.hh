// Plots of the command line (compare studies, force–displacement curves):
// drawn by the matplotlib scripts in scripts/, run as a child process so
// that the executables need no plotting library; a missing matplotlib
// costs the plot, never the run's results.
#pragma once

#include <string>
#include <vector>

namespace cmg::apps {

/// `s` quoted for /bin/sh ('...' with embedded quotes escaped).
std::string shell_quote(const std::string& s);

/// The folder of the plot scripts: the source tree's scripts/ (compiled
/// in), else ./scripts.
std::string scripts_directory();

/// Runs python3 scripts/<script> with `args`; false (with a warning on
/// stderr naming `who`) if it fails.
bool run_plot_script(const std::string& script, const std::vector<std::string>& args, const std::string& who);

/// folder/png: the contact force against the obstacle displacement (or the
/// load parameter) from folder/csv (apps/large_deformation_run.hh).
bool plot_load_steps(const std::string& folder, const std::string& csv, const std::string& png);

}  // namespace cmg::apps
