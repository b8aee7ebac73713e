#include "apps/compare_command.hh"

#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/constrained_solve.hh"
#include "apps/json.hh"
#include "apps/output_paths.hh"
#include "apps/parameters.hh"
#include "apps/plots.hh"
#include "apps/run_config.hh"
#include "solver/box_solver.hh"
#include "solver/linear_solver.hh"

namespace cmg::apps {
namespace {

namespace fs = std::filesystem;

std::string self_executable(const char* argv0) {
  char buf[4096];
  const ssize_t n = readlink("/proc/self/exe", buf, sizeof buf - 1);
  if (n > 0) return std::string(buf, static_cast<std::size_t>(n));
  return argv0;
}

/// Runs `contactmg run` in a child process; returns its exit status.
int run_child(const std::string& exe, const std::string& params, const std::vector<std::string>& sets,
              const std::string& json, const std::string& extra, const std::string& log,
              const std::string& max_memory) {
  std::string cmd = shell_quote(exe) + " run " + shell_quote(params) + " --quiet --json " + shell_quote(json);
  if (!max_memory.empty()) cmd += " --max-memory " + shell_quote(max_memory);
  for (const auto& s : sets) cmd += " --set " + shell_quote(s);
  cmd += " " + extra + " > " + shell_quote(log) + " 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : 99;
}

/// The last line of a child's log that says "error:" (what made it fail),
/// or "" — so that compare names the cause, not only where to look.
std::string error_line_of(const std::string& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find("error:") != std::string::npos) last = line;
  return last;
}

Json read_json(const std::string& file) {
  std::ifstream in(file);
  if (!in) return Json();
  std::stringstream ss;
  ss << in.rdbuf();
  try {
    return Json::parse(ss.str());
  } catch (const std::exception&) {
    return Json();
  }
}

/// The exit status of several runs: the most severe one (3 other error >
/// 2 bad input > 1 not converged > 0), as README's contract orders them.
int worst_status(int a, int b) {
  auto rank = [](int s) { return s == 0 ? 0 : s == 1 ? 1 : s == 2 ? 2 : 3; };
  return rank(a) >= rank(b) ? rank(a) : rank(b);
}

double number_or(const Json& j, const char* key, double fallback) {
  return j.has(key) && !j.at(key).is_null() ? j.at(key).number() : fallback;
}

}  // namespace

namespace {

/// --levels first:last (default 1..the file's mesh.levels).
std::pair<int, int> level_range(const CompareOptions& options, const RunConfig& cfg) {
  int first = std::min(1, cfg.levels), last = cfg.levels;
  if (options.levels.empty()) return {first, last};
  // The whole argument must be N or N:M (std::stoi alone would read "1:2:9" as 1:2).
  std::size_t end_first = 0, end_last = 0;
  const auto colon = options.levels.find(':');
  const std::string a = options.levels.substr(0, colon);
  const std::string b = colon == std::string::npos ? a : options.levels.substr(colon + 1);
  try {
    first = std::stoi(a, &end_first);
    last = std::stoi(b, &end_last);
  } catch (const std::exception&) {
    throw InputError("--levels '" + options.levels + "': expected first:last");
  }
  if (end_first != a.size() || end_last != b.size())
    throw InputError("--levels '" + options.levels + "': expected first:last (two whole numbers)");
  if (first < 0 || last < first || last > 12) throw InputError("--levels '" + options.levels + "': bad range");
  return {first, last};
}

/// A solver of a large-deformation study: "OUTER/INNER" (trust-region or
/// newton around a box solver), or a box solver alone (the file's outer loop).
struct SolverName {
  std::string outer, inner;
};
SolverName split_solver_name(const std::string& name) {
  const auto slash = name.find('/');
  if (slash == std::string::npos) return {"", name};
  return {name.substr(0, slash), name.substr(slash + 1)};
}

/// The solvers of the libraries' registries (projected GS alone is too slow
/// for a default study, and the PETSc peers need contactmg-petsc and PETSc:
/// asked for by name only); unknown names are refused. Large-deformation
/// files take OUTER/INNER names, and by default compare both outer loops
/// around TNNMG and pdas-mg: trust-region TNNMG against the load-stepped
/// semi-smooth Newton method of finite-deformation codes.
std::vector<std::string> solvers_to_compare(const CompareOptions& options, const RunConfig& cfg) {
  std::vector<std::string> names = cfg.constrained() ? solver::box_solver_names() : solver::linear_solver_names();
  if (cfg.constrained())  // run by contactmg-petsc (asked for by name only)
    for (const char* p : {"petsc-rsls", "petsc-ssls"})
      if (std::find(names.begin(), names.end(), p) == names.end()) names.push_back(p);
  std::vector<std::string> solvers = options.solvers;
  if (solvers.empty() && cfg.large_deformation())
    solvers = {"trust-region/tnnmg", "trust-region/pdas-mg", "newton/tnnmg", "newton/pdas-mg"};
  if (solvers.empty())
    for (const auto& name : names)
      if (name != "pgs" && name.rfind("petsc-", 0) != 0) solvers.push_back(name);
  for (const auto& name : solvers) {
    const SolverName n = split_solver_name(name);
    if (!n.outer.empty() && !cfg.large_deformation())
      throw InputError(fmt::format(
          "--solvers: '{}' names an outer loop, which only large-deformation runs have (a [materials.NAME] model "
          "= \"svk\" or \"neo-hooke\")",
          name));
    if (!n.outer.empty() && n.outer != "trust-region" && n.outer != "newton")
      throw InputError(
          fmt::format("--solvers: '{}': the outer loop '{}' is not one of trust-region, newton", name, n.outer));
    if (std::find(names.begin(), names.end(), n.inner) == names.end())
      throw InputError(fmt::format(
          "--solvers: '{}' is not a solver for a {} problem (known: {}{})", name, cfg.problem, fmt::join(names, ", "),
          cfg.large_deformation() ? "; or OUTER/INNER with OUTER trust-region or newton" : ""));
  }
  return solvers;
}

/// The executable that runs `solver`: this one, or for the PETSc solvers
/// (if this one lacks them) contactmg-petsc beside it. Throws InputError if
/// there is none (a build without PETSc).
std::string executable_for(const std::string& solver, const RunConfig& cfg, const std::string& self) {
  std::string why;
  if (!cfg.constrained() || box_solver_available(solver, &why)) return self;
#ifdef CONTACTMG_HAVE_PETSC
  const fs::path petsc = fs::path(self).parent_path() / "contactmg-petsc";
  if (fs::exists(petsc)) return petsc.string();
  throw InputError(fmt::format("--solvers: {} needs {}, which is missing", solver, petsc.string()));
#else
  throw InputError(fmt::format("--solvers: {}", why));
#endif
}

/// The reference: TNNMG to round-off (constrained) or CHOLMOD (linear).
/// Returns the exit status for compare to give up with, or 0.
int run_reference(const std::string& exe, const CompareOptions& options, const RunConfig& cfg,
                  std::vector<std::string> sets, const fs::path& dir, int first, int last) {
  std::printf("compare: reference solution (%s) on levels %d..%d\n", cfg.constrained() ? "tnnmg, 1e-13" : "direct",
              first, last);
  if (cfg.constrained()) {
    sets.push_back("solver.type=tnnmg");
    sets.push_back("solver.tolerance=1e-13");
    sets.push_back("solver.max_iterations=300");
  } else {
    sets.push_back("solver.type=direct");
  }
  const std::string ref_bin = (dir / "reference.bin").string();
  const int status =
      run_child(exe, options.parameter_file, sets, (dir / "reference.json").string(),
                "--solutions-out " + shell_quote(ref_bin), (dir / "reference.log").string(), options.max_memory);
  if (status == 1)
    std::fprintf(stderr, "compare: warning: the reference run stopped before 1e-13 (round-off?), see %s\n",
                 (dir / "reference.log").c_str());
  if (status != 0 && status != 1) {
    const std::string why = error_line_of((dir / "reference.log").string());
    std::fprintf(stderr, "compare: the reference run failed (status %d), see %s%s%s\n", status,
                 (dir / "reference.log").c_str(), why.empty() ? "" : ":\n  ", why.c_str());
    return status == 2 ? 2 : 3;  // bad input, or an error of another kind (README: exit status)
  }
  return 0;
}

/// One row of the table per level of a solver's report (printed, and
/// appended to the CSV).
Json level_row(const Json& report, const Json& l, const std::string& s, std::string& csv) {
  Json row = Json::object();
  row["level"] = l.at("level").number();
  row["dofs"] = l.at("dofs").number();
  row["solver"] = s;
  row["converged"] = l.at("converged").boolean();
  row["iterations"] = l.at("iterations").number();
  row["inner_iterations"] = number_or(l, "inner_iterations", 0);
  row["rate"] = number_or(l, "rate", NAN);  // null: non-finite (a diverged solver)
  row["time_setup"] = l.at("time").at("setup").number();
  row["time_solve"] = l.at("time").at("solve").number();
  row["peak_memory_bytes"] = number_or(report, "peak_memory_bytes", 0);
  row["active_dofs"] = number_or(l, "active_dofs", 0);
  row["energy_norm_difference"] = number_or(l, "reference_error", -1);
  row["history"] = l.at("history");
  if (l.has("error_history")) row["error_history"] = l.at("error_history");
  if (l.has("reason")) row["reason"] = l.at("reason");
  std::printf("%5.0f %10.0f %-20s %5s %6.0f %6.0f %7.3f %9.3f %9.3f %10.1f %8.0f %10.2e\n", row.at("level").number(),
              row.at("dofs").number(), s.c_str(), row.at("converged").boolean() ? "yes" : "NO",
              row.at("iterations").number(), row.at("inner_iterations").number(), row.at("rate").number(),
              row.at("time_setup").number(), row.at("time_solve").number(), row.at("peak_memory_bytes").number() / 1e6,
              row.at("active_dofs").number(), row.at("energy_norm_difference").number());
  csv += fmt::format("{},{},{},{},{},{},{},{},{},{},{},{}\n", row.at("level").number(), row.at("dofs").number(), s,
                     row.at("converged").boolean() ? 1 : 0, row.at("iterations").number(),
                     row.at("inner_iterations").number(), row.at("rate").number(), row.at("time_setup").number(),
                     row.at("time_solve").number(), row.at("peak_memory_bytes").number(),
                     row.at("active_dofs").number(), row.at("energy_norm_difference").number());
  return row;
}

}  // namespace

int compare_command(const CompareOptions& options, const char* self) {
  const std::string exe = options.executable.empty() ? self_executable(self) : options.executable;
  const RunConfig cfg = read_run_config(options.parameter_file, options.overrides);
  const auto [first, last] = level_range(options, cfg);
  const std::vector<std::string> solvers = solvers_to_compare(options, cfg);
  std::vector<std::string> executables;  // per solver; before any run, so that a missing one fails fast
  for (const auto& s : solvers) executables.push_back(executable_for(split_solver_name(s).inner, cfg, exe));
  const fs::path dir = options.output_directory;
  check_output_directory(dir.string(), "--output");
  fs::create_directories(dir);  // the children's logs go there

  std::vector<std::string> base = options.overrides;
  base.push_back(fmt::format("mesh.levels={}", last));
  base.push_back("solver.levels=all");
  base.push_back(fmt::format("solver.first_level={}", first));
  base.push_back("output.write=false");
  if (const int status = run_reference(exe, options, cfg, base, dir, first, last)) return status;
  const std::string ref_bin = (dir / "reference.bin").string();

  Json out = Json::object();
  out["parameters"] = options.parameter_file;
  out["levels"] = Json(std::vector<double>{static_cast<double>(first), static_cast<double>(last)});
  Json rows = Json::array();
  std::string csv =
      "level,dofs,solver,converged,iterations,inner_iterations,rate,time_setup,time_solve,peak_memory_bytes,"
      "active_dofs,energy_norm_difference\n";
  std::printf("\n%5s %10s %-20s %5s %6s %6s %7s %9s %9s %10s %8s %10s\n", "level", "dofs", "solver", "conv", "iter",
              "inner", "rate", "setup[s]", "solve[s]", "peak[MB]", "active", "|x-x*|_A");
  int exit_status = 0;
  for (std::size_t k = 0; k < solvers.size(); ++k) {
    const std::string& s = solvers[k];
    std::vector<std::string> sets = base;
    const SolverName name = split_solver_name(s);
    sets.push_back("solver.type=" + name.inner);
    if (!name.outer.empty()) sets.push_back("solver.outer=\"" + name.outer + "\"");
    if (s == "pgs") sets.push_back("solver.max_iterations=20000");
    std::string file = s;  // the children's files: OUTER-INNER.json and .log
    std::replace(file.begin(), file.end(), '/', '-');
    const std::string json = (dir / (file + ".json")).string();
    const auto t0 = std::chrono::steady_clock::now();
    const int status =
        run_child(executables[k], options.parameter_file, sets, json, "--reference " + shell_quote(ref_bin),
                  (dir / (file + ".log")).string(), options.max_memory);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    Json report = read_json(json);
    if (report.is_null() || !report.has("levels")) {
      const std::string why = error_line_of((dir / (file + ".log")).string());
      std::fprintf(stderr, "compare: %s failed (status %d) without a report, see %s%s%s\n", s.c_str(), status,
                   (dir / (file + ".log")).c_str(), why.empty() ? "" : ":\n  ", why.c_str());
      exit_status = worst_status(exit_status, status == 0 || status == 1 ? 3 : status);
      continue;
    }
    exit_status = worst_status(exit_status, status);
    const Json& levels = report.at("levels");
    for (std::size_t i = 0; i < levels.size(); ++i) rows.push_back(level_row(report, levels.at(i), s, csv));
    std::printf("      (%s: %.1f s wall for all levels, exit status %d)\n", s.c_str(), wall, status);
  }
  out["rows"] = std::move(rows);
  write_text_file((dir / "compare.json").string(), out.dump());
  write_text_file((dir / "compare.csv").string(), csv);

  const bool plotted = run_plot_script("plot_compare.py", {(dir / "compare.json").string(), dir.string()}, "compare");
  std::printf("\ncompare: wrote %s/compare.csv, compare.json and the plots\n", dir.c_str());
  return worst_status(exit_status, plotted ? 0 : 3);
}

}  // namespace cmg::apps
