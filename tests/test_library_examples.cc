// The library examples (apps/examples/) against `contactmg run` on the same
// parameter file: a C++ user who builds the problem through
// contact::ContactProblem, with no setting taken from apps/, gets the run's
// iterations, rate, energy, active set and maximal pressure.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <sstream>
#include <string>

#include "test_apps_run.hh"

namespace cmg::apps::test {
namespace {

/// Runs an example program; its "key value" lines as numbers.
std::map<std::string, double> run_example(const std::string& name, int& status) {
  const std::string exe = std::string(CONTACTMG_BINARY_DIR) + "/apps/examples/example_" + name;
  FILE* pipe = popen((exe + " " + kData + " 2>&1").c_str(), "r");
  EXPECT_NE(pipe, nullptr) << exe;
  std::map<std::string, double> figures;
  char line[512];
  while (pipe && std::fgets(line, sizeof line, pipe)) {
    std::istringstream in(line);
    std::string key, rest;
    double value;
    if (in >> key >> value && !(in >> rest)) figures[key] = value;
  }
  status = pipe ? pclose(pipe) : -1;
  return figures;
}

void expect_same_as_run(const std::string& example, const std::string& params) {
  int status = -1;
  const auto ex = run_example(example, status);
  ASSERT_EQ(status, 0) << example;
  const Json report = run_parameters(params, {});
  const Json& lv = report.at("levels").at(report.at("levels").size() - 1);
  EXPECT_EQ(ex.at("dofs"), lv.at("dofs").number());
  EXPECT_EQ(ex.at("iterations"), lv.at("iterations").number());
  EXPECT_NEAR(ex.at("rate"), lv.at("rate").number(), 1e-12);
  EXPECT_NEAR(ex.at("energy"), lv.at("energy").number(), 1e-12 * std::fabs(lv.at("energy").number()));
  EXPECT_EQ(ex.at("active_nodes"), lv.at("active_nodes").number());
  EXPECT_NEAR(ex.at("max_pressure"), lv.at("max_pressure").number(), 1e-10 * lv.at("max_pressure").number());
}

TEST(LibraryExamples, OneBodySignoriniReproducesContactmgRun) {
  expect_same_as_run("signorini_one_body", "hertz_cylinder.toml");
}

TEST(LibraryExamples, TwoBodyMortarReproducesContactmgRun) {
  expect_same_as_run("mortar_two_bodies", "hertz_two_cylinders.toml");
}

}  // namespace
}  // namespace cmg::apps::test
