// `contactmg compare` on the shipped contact examples (active-set issue):
// every solver that converges reaches the same discrete solution (energy-norm
// difference to the reference <= 1e-8 relative) and the same active set;
// pdas-cholmod and pdas-mg agree in their number of active-set steps within
// 2; the table, the JSON and the plots are written.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include "apps/compare_command.hh"
#include "apps/json.hh"
#include "apps/parameters.hh"

using namespace cmg::apps;
namespace fs = std::filesystem;

namespace {

// Per process: the same tests run at once from two build trees must not
// remove each other's files.
fs::path scratch_directory(const std::string& name) {
  return fs::temp_directory_path() / (name + "_" + std::to_string(getpid()));
}

Json compare(const std::string& example, const std::string& levels, const std::vector<std::string>& sets = {},
             const std::vector<std::string>& solvers = {"tnnmg", "mmg", "pdas-cholmod", "pdas-mg"}) {
  CompareOptions o;
  o.parameter_file = std::string(CONTACTMG_DATA_DIR) + "/" + example;
  o.solvers = solvers;
  o.levels = levels;
  o.overrides = sets;
  o.output_directory = (scratch_directory("contactmg_test_compare") / fs::path(example).stem()).string();
  o.executable = std::string(CONTACTMG_BINARY_DIR) + "/apps/contactmg";
  fs::remove_all(o.output_directory);
  EXPECT_EQ(compare_command(o, "contactmg"), 0) << example;
  std::ifstream in(fs::path(o.output_directory) / "compare.json");
  std::stringstream ss;
  ss << in.rdbuf();
  for (const char* f : {"compare.csv", "compare.json", "convergence.png", "iterations.png", "time.png"}) {
    EXPECT_TRUE(fs::exists(fs::path(o.output_directory) / f)) << f;
    if (fs::exists(fs::path(o.output_directory) / f)) {
      EXPECT_GT(fs::file_size(fs::path(o.output_directory) / f), 500u) << f;
    }
  }
  return Json::parse(ss.str());
}

void expect_agreement(const Json& c, const std::string& what) {
  const Json& rows = c.at("rows");
  ASSERT_GT(rows.size(), 0u);
  std::map<double, double> active;                        // level -> active dofs (of the first solver)
  std::map<double, std::map<std::string, double>> steps;  // level -> solver -> iterations
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Json& r = rows.at(i);
    const double level = r.at("level").number();
    const std::string s = r.at("solver").string();
    SCOPED_TRACE(what + " " + s + " level " + std::to_string(level));
    EXPECT_TRUE(r.at("converged").boolean());
    EXPECT_GE(r.at("energy_norm_difference").number(), 0.0);
    EXPECT_LE(r.at("energy_norm_difference").number(), 1e-8);
    if (!active.count(level)) active[level] = r.at("active_dofs").number();
    EXPECT_EQ(r.at("active_dofs").number(), active[level]);
    steps[level][s] = r.at("iterations").number();
  }
  for (auto& [level, by] : steps) {
    std::printf("%s level %g: tnnmg %g, mmg %g, pdas-cholmod %g, pdas-mg %g iterations\n", what.c_str(), level,
                by["tnnmg"], by["mmg"], by["pdas-cholmod"], by["pdas-mg"]);
    EXPECT_LE(std::abs(by["pdas-cholmod"] - by["pdas-mg"]), 2) << what << " level " << level;
  }
}

}  // namespace

TEST(Compare, MembraneObstacle) { expect_agreement(compare("membrane_obstacle.toml", "2:5"), "membrane"); }
TEST(Compare, HertzCylinder) { expect_agreement(compare("hertz_cylinder.toml", "1:3"), "hertz cylinder"); }
TEST(Compare, HertzSphere) { expect_agreement(compare("hertz_sphere.toml", "1:1", {"mesh.size=0.3"}), "hertz sphere"); }
TEST(Compare, Indentation) { expect_agreement(compare("indentation.toml", "1:2"), "indentation"); }
// Two bodies: the mortar basis change feeds all four solvers the same problem.
TEST(Compare, TwoCylindersMortar) {
  expect_agreement(compare("hertz_two_cylinders.toml", "1:3"), "two cylinders (mortar)");
}

// Large deformation: the inner solvers of the outer loop (trust region,
// and Newton) reach the same final state; the table has their inner
// iterations and the active contact nodes.
TEST(Compare, LargeDeformationInnerSolvers) {
  for (const char* outer : {"trust-region", "newton"}) {
    const Json c = compare("compression_neo_hooke.toml", "0:1", {std::string("solver.outer=\"") + outer + "\""},
                           {"tnnmg", "pdas-cholmod", "pdas-mg"});
    expect_agreement(c, std::string("compression, ") + outer);
    for (std::size_t i = 0; i < c.at("rows").size(); ++i)
      EXPECT_GT(c.at("rows").at(i).at("inner_iterations").number(), 0);
  }
}

// Both outer loops in one table (OUTER/INNER names): trust-region TNNMG and
// semi-smooth Newton (inner pdas-mg) reach the same state.
TEST(Compare, BothOuterLoopsInOneTable) {
  const Json c =
      compare("compression_neo_hooke.toml", "0:1", {}, {"trust-region/tnnmg", "newton/pdas-mg", "newton/tnnmg"});
  expect_agreement(c, "compression, both outer loops");
  std::set<std::string> names;
  for (std::size_t i = 0; i < c.at("rows").size(); ++i) names.insert(c.at("rows").at(i).at("solver").string());
  EXPECT_EQ(names, (std::set<std::string>{"trust-region/tnnmg", "newton/pdas-mg", "newton/tnnmg"}));
  // An outer loop is for large-deformation files only, and must be one of the two.
  CompareOptions o;
  o.parameter_file = std::string(CONTACTMG_DATA_DIR) + "/hertz_cylinder.toml";
  o.solvers = {"newton/tnnmg"};
  o.output_directory = (scratch_directory("contactmg_test_compare") / "outer_linear").string();
  EXPECT_THROW(compare_command(o, "contactmg"), cmg::apps::InputError);
  o.parameter_file = std::string(CONTACTMG_DATA_DIR) + "/compression_neo_hooke.toml";
  o.solvers = {"line-search/tnnmg"};
  EXPECT_THROW(compare_command(o, "contactmg"), cmg::apps::InputError);
}

// A file the runs refuse: compare ends with the children's status (2, bad
// input) and quotes the cause from the reference run's log, not only its path.
TEST(Compare, ARefusedRunIsReportedWithItsCause) {
  CompareOptions o;
  o.parameter_file = std::string(CONTACTMG_DATA_DIR) + "/hertz_cylinder.toml";
  o.solvers = {"tnnmg", "pdas-mg"};
  o.levels = "1:1";
  o.overrides = {"contact.search_distance=0.001"};  // shorter than the approach: nodes pass into the plane
  o.output_directory = (scratch_directory("contactmg_test_compare") / "refused").string();
  o.executable = std::string(CONTACTMG_BINARY_DIR) + "/apps/contactmg";
  fs::remove_all(o.output_directory);
  testing::internal::CaptureStderr();
  const int status = compare_command(o, "contactmg");
  const std::string err = testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 2);
  EXPECT_NE(err.find("the reference run failed (status 2)"), std::string::npos) << err;
  EXPECT_NE(err.find("lie inside the obstacle"), std::string::npos) << err;
}

TEST(Bench, QuickSetWritesOneReport) {
  const auto file = scratch_directory("contactmg_test_bench") / "bench.json";
  fs::remove_all(file.parent_path());
  BenchOptions o;
  o.quick = true;
  o.output_file = file.string();
  o.executable = std::string(CONTACTMG_BINARY_DIR) + "/apps/contactmg";
  EXPECT_EQ(bench_command(o, "contactmg"), 0);
  std::ifstream in(file);
  std::stringstream ss;
  ss << in.rdbuf();
  const Json b = Json::parse(ss.str());
  EXPECT_FALSE(b.at("machine").at("cpu").string().empty());
  EXPECT_FALSE(b.at("machine").at("blas").string().empty());
  ASSERT_GE(b.at("cases").size(), 7u);
  for (std::size_t i = 0; i < b.at("cases").size(); ++i) {
    const Json& c = b.at("cases").at(i);
    EXPECT_EQ(c.at("status").number(), 0) << c.at("name").string();
    EXPECT_TRUE(c.at("report").at("converged").boolean()) << c.at("name").string();
  }
}
