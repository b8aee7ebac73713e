// `contactmg compare`: every solver on every level of one problem, each run
// in its own process (so that each has its own peak memory), measured against
// one reference solution (TNNMG to 1e-14, or a direct solve for linear
// problems). Writes compare.csv, compare.json and PNG plots (convergence
// histories, iterations vs level, time vs dofs) through
// scripts/plot_compare.py (matplotlib).
//
// `contactmg bench`: the fixed benchmark set (obstacle and Hertz examples and
// the linear cube at increasing sizes, up to about 1e6 dofs in 3D), one JSON
// file with all figures and the machine description, to track performance
// from commit to commit; --quick runs a small version.
#pragma once

#include <string>
#include <vector>

namespace cmg::apps {

struct CompareOptions {
  std::string parameter_file;
  std::vector<std::string> solvers;    ///< empty: all solvers for the problem type
  std::string levels;                  ///< "2:6"; empty: 1:mesh.levels
  std::vector<std::string> overrides;  ///< --set, passed to every run
  std::string output_directory = "out/compare";
  std::string executable;  ///< the contactmg program for the runs; empty: this program
  std::string max_memory;  ///< --max-memory, passed to every run; empty: the runs' default
};

struct BenchOptions {
  bool quick = false;
  std::string output_file = "out/bench.json";
  std::string data_directory;          ///< default: the source tree's data/
  std::string executable;              ///< the contactmg program for the runs; empty: this program
  std::vector<std::string> overrides;  ///< --set for every case, after the case's own
};

/// `self` = argv[0] (the runs are started as child processes of this program).
int compare_command(const CompareOptions& options, const char* self);
int bench_command(const BenchOptions& options, const char* self);

/// The processor's model name (/proc/cpuinfo), for bench reports.
std::string cpu_model();

}  // namespace cmg::apps
