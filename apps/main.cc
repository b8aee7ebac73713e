// contactmg: the command line of ContactMG.
//
//   contactmg run PARAMS.toml [--set section.key=value ...] [--json REPORT.json] [--output DIR]
//   contactmg run PARAMS.toml [--set ...] --print-config   (the effective configuration, as a parameter file)
//   contactmg help [KEY]   (the parameter file's keys: type, default, range, help; KEY may be a prefix)
//   contactmg compare PARAMS.toml --solvers tnnmg,mmg,pdas-cholmod,pdas-mg --levels 2:6 [--output DIR]
//   contactmg bench [--quick] [--output bench.json] [--set section.key=value ...]
//
// Exit status: 0 success, 1 a solver did not converge, 2 bad input, 3 other errors.
//
// Built twice: contactmg, and (with PETSc) contactmg-petsc — the same
// commands with the PETSc solvers petsc-rsls, petsc-ssls registered and
// without the XDMF/HDF5 writer (apps/CMakeLists.txt says why).
#include <fmt/format.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <new>

#include "apps/compare_command.hh"
#include "apps/memory.hh"
#include "apps/parameters.hh"
#include "apps/resource_limits.hh"
#include "apps/run_command.hh"
#include "apps/run_config.hh"
#ifdef CONTACTMG_WITH_PETSC
#include "petsc/petsc_vi.hh"
#endif

namespace {

// The subcommands' options, each bound to its options struct.
CLI::App* add_run_command(CLI::App& app, cmg::apps::RunOptions& run) {
  auto* run_cmd = app.add_subcommand("run", "solve the problem described by a parameter file");
  run_cmd->add_option("parameters", run.parameter_file, "TOML parameter file")->required();
  run_cmd->add_option("--set", run.overrides, "override a parameter: section.key=value")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  run_cmd->add_option("--json", run.json_report, "write the JSON report to this file");
  run_cmd->add_option("--output", run.output_directory, "output directory (HDF5/XDMF)");
  run_cmd->add_flag("--quiet,-q", run.quiet, "no iteration tables");
  run_cmd->add_option("--reference", run.reference_in, "solutions per level to measure the error against");
  run_cmd->add_option("--solutions-out", run.solutions_out, "write the solutions per level (binary)");
  run_cmd->add_option("--max-memory", run.max_memory,
                      "refuse runs whose estimated size exceeds this (16G, 800M; default 3/4 of the memory)");
  run_cmd->add_option("--checkpoint", run.checkpoint_directory,
                      "large deformation: write the state after every load step into this directory");
  run_cmd->add_option("--restart", run.restart_directory,
                      "large deformation: resume from the checkpoint in this directory (same parameters)");
  run_cmd->add_flag("--print-config", run.print_config,
                    "print the effective configuration (every key, its value and source) as TOML and exit");
  return run_cmd;
}

CLI::App* add_compare_command(CLI::App& app, cmg::apps::CompareOptions& compare) {
  auto* compare_cmd = app.add_subcommand("compare", "run several solvers on every level of one problem");
  compare_cmd->add_option("parameters", compare.parameter_file, "TOML parameter file")->required();
  compare_cmd->add_option("--solvers", compare.solvers, "comma-separated solver names")->delimiter(',');
  compare_cmd->add_option("--levels", compare.levels, "levels first:last (refinements)");
  compare_cmd->add_option("--set", compare.overrides, "override a parameter: section.key=value")
      ->expected(1)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll);
  compare_cmd->add_option("--output", compare.output_directory, "directory for the table, JSON and plots");
  compare_cmd->add_option("--max-memory", compare.max_memory, "passed to every run (see run --help)");
  return compare_cmd;
}

CLI::App* add_bench_command(CLI::App& app, cmg::apps::BenchOptions& bench) {
  auto* bench_cmd = app.add_subcommand("bench", "run the fixed benchmark set and write one JSON file");
  bench_cmd->add_flag("--quick", bench.quick, "a small version (under a minute)");
  bench_cmd->add_option("--output", bench.output_file, "the JSON file");
  bench_cmd->add_option("--data", bench.data_directory, "the directory of the shipped examples");
  bench_cmd->add_option("--set", bench.overrides,
                        "an override for every case, after the case's own (section.key=value; repeatable), e.g. "
                        "mesh.node_ordering=refinement to measure a change side by side");
  bench_cmd->add_option("--executable", bench.executable, "the contactmg program the cases run (default: this one)");
  return bench_cmd;
}

}  // namespace

int main(int argc, char** argv) {
  cmg::apps::keep_freed_memory();
  cmg::apps::single_threaded_blas();
#ifdef CONTACTMG_WITH_PETSC
  // PETSc (with MPI as a singleton: 0.4 s of topology discovery here) once,
  // at start-up, so that no level's set-up time carries it.
  cmg::petsc::initialize();
  cmg::petsc::register_solvers();
#endif
  CLI::App app{"ContactMG: monotone multigrid for contact problems of elastic bodies"};
  app.require_subcommand(1);

  cmg::apps::RunOptions run;
  CLI::App* run_cmd = add_run_command(app, run);
  cmg::apps::CompareOptions compare;
  CLI::App* compare_cmd = add_compare_command(app, compare);
  cmg::apps::BenchOptions bench;
  CLI::App* bench_cmd = add_bench_command(app, bench);

  std::string help_key;
  auto* help_cmd = app.add_subcommand("help", "list the parameter file's keys with type, default and help");
  help_cmd->add_option("key", help_key, "a key (solver.tolerance) or a prefix (solver); none: all keys");

  // Usage errors are bad input: exit status 2, as every other input error
  // (CLI11's own codes, 106 and up, are not the contract of the README).
  // An unknown command word: CLI11 would only say that one is required.
  if (argc > 1 && argv[1][0] != '-') {
    bool known = false;
    for (const CLI::App* sub : {run_cmd, compare_cmd, bench_cmd, help_cmd}) known = known || sub->check_name(argv[1]);
    if (!known) {
      std::fprintf(stderr, "contactmg: error: unknown command '%s' (commands: run, compare, bench, help; see --help)\n",
                   argv[1]);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return 2;
  }
  try {
    if (*run_cmd) return cmg::apps::run_command(run);
    if (*help_cmd) {
      std::fputs(cmg::apps::describe_keys(cmg::apps::run_config_keys(), help_key).c_str(), stdout);
      return 0;
    }
    if (*compare_cmd) return cmg::apps::compare_command(compare, argv[0]);
    if (*bench_cmd) return cmg::apps::bench_command(bench, argv[0]);
  } catch (const cmg::apps::InputError& e) {
    std::fprintf(stderr, "contactmg: error: %s\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {
    // Past the size estimate (resource_limits.hh), which is a lower bound.
    std::fprintf(stderr,
                 "contactmg: error: out of memory (peak %s of %s); the problem is too large for this machine: "
                 "lower mesh.levels or coarsen the mesh\n",
                 cmg::apps::format_bytes(static_cast<double>(cmg::apps::peak_memory_bytes())).c_str(),
                 cmg::apps::format_bytes(static_cast<double>(cmg::apps::machine_memory_bytes())).c_str());
    return 3;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "contactmg: error: %s\n", e.what());
    return 3;
  }
  return 0;
}
