// Helpers of the apps tests: `contactmg run` in-process on a parameter file.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "apps/json.hh"
#include "apps/parameters.hh"
#include "apps/run_command.hh"

namespace cmg::apps::test {

inline const std::string kData = CONTACTMG_DATA_DIR;

/// A name in data/, or an absolute path.
inline std::string parameter_path(const std::string& params) {
  return params.front() == '/' ? params : kData + "/" + params;
}

/// The exit status a shipped example declares in its header ("# Run: ...
/// (exit status N)"), 0 if it declares none: an example may show how a run
/// that cannot converge ends.
inline int declared_exit_status(const std::string& params) {
  std::ifstream in(parameter_path(params));
  std::string line;
  while (std::getline(in, line) && line.rfind("#", 0) == 0) {
    const auto at = line.find("(exit status ");
    if (line.rfind("# Run:", 0) == 0 && at != std::string::npos) return std::stoi(line.substr(at + 13));
  }
  return 0;
}

/// The test an example names in its header ("# Tested by: Suite.Name"):
/// one that runs it on a cheaper variant with checks of its own, because
/// the example at mesh.levels = 1 takes minutes. Empty if none.
inline std::string declared_test(const std::string& params) {
  std::ifstream in(parameter_path(params));
  std::string line;
  while (std::getline(in, line) && line.rfind("#", 0) == 0)
    if (line.rfind("# Tested by: ", 0) == 0) return line.substr(13);
  return "";
}

/// Runs `params` with the overrides and checks the exit status. Without an
/// output directory nothing is written (output.write = false).
inline Json run_parameters(const std::string& params, std::vector<std::string> sets, int expected_status = 0,
                           const std::string& output_directory = "") {
  RunOptions o;
  o.parameter_file = parameter_path(params);
  o.overrides = std::move(sets);
  if (output_directory.empty())
    o.overrides.push_back("output.write=false");
  else
    o.output_directory = output_directory;
  o.quiet = true;
  Json report;
  EXPECT_EQ(run_command(o, &report), expected_status) << params;
  return report;
}

/// The InputError message of running `params` (a test failure if there is
/// none). With an output directory (and a report file in it) also checks that
/// nothing was written there.
inline std::string input_error_of(const std::string& params, std::vector<std::string> sets,
                                  const std::string& output_directory = "") {
  namespace fs = std::filesystem;
  RunOptions o;
  o.parameter_file = parameter_path(params);
  o.overrides = std::move(sets);
  if (output_directory.empty()) {
    o.overrides.push_back("output.write=false");
  } else {
    fs::remove_all(output_directory);
    o.output_directory = output_directory;
    o.json_report = (fs::path(output_directory) / "report.json").string();
  }
  o.quiet = true;
  std::string message;
  try {
    run_command(o);
  } catch (const InputError& e) {
    message = e.what();
  }
  EXPECT_FALSE(message.empty()) << "no InputError for " << params;
  if (!output_directory.empty()) {
    EXPECT_FALSE(fs::exists(output_directory)) << "output written despite the error (" << params << ")";
  }
  return message;
}

}  // namespace cmg::apps::test
