// `contactmg run --print-config` and `contactmg help` (issue 9, item 3): the
// effective configuration of every shipped example, saved elsewhere and run
// again, gives the same result; each key shows its source; numbers and
// expressions round-trip exactly; the help lists the declared keys, with the
// defaults the reader uses.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "apps/json.hh"
#include "apps/parameters.hh"
#include "apps/run_config.hh"
#include "test_apps_run.hh"

using namespace cmg::apps;
namespace fs = std::filesystem;

namespace {

fs::path scratch_dir() {
  // One per process: CTest runs the test cases of this file in parallel.
  const auto dir = fs::temp_directory_path() / ("contactmg_test_print_config_" + std::to_string(getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string write_file(const std::string& name, const std::string& text) {
  const auto path = scratch_dir() / name;
  std::ofstream(path) << text;
  return path.string();
}

std::string read_text(const fs::path& path) {
  std::ifstream in(path);
  return std::string((std::istreambuf_iterator<char>(in)), {});
}

/// The printed configuration of `params`, saved in the scratch directory: not
/// beside the example, so that a mesh path relative to it would break.
std::string printed_copy(const std::string& params, const std::vector<std::string>& sets, const std::string& name) {
  return write_file(name, config_file_text(read_run_config(test::parameter_path(params), sets)));
}

/// The line of `text` that starts with `start` (empty: none).
std::string line_starting(const std::string& text, const std::string& start) {
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (line.rfind(start, 0) == 0) return line;
  return "";
}

bool ends_with(const std::string& s, const std::string& end) {
  return s.size() >= end.size() && s.compare(s.size() - end.size(), end.size(), end) == 0;
}

struct Shell {
  int status = -1;
  std::string out, err;
};

/// The contactmg binary with `args` (shell words).
Shell contactmg(const std::string& args) {
  const std::string bin = std::string(CONTACTMG_BINARY_DIR) + "/apps/contactmg";
  const auto out = scratch_dir() / "stdout.txt", err = scratch_dir() / "stderr.txt";
  const int rc = std::system(fmt::format("'{}' {} > '{}' 2> '{}'", bin, args, out.string(), err.string()).c_str());
  Shell s;
  s.status = WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
  s.out = read_text(out);
  s.err = read_text(err);
  return s;
}

void expect_same_result(const Json& a, const Json& b) {
  EXPECT_EQ(a.at("converged").boolean(), b.at("converged").boolean());
  const double ea = a.at("result").at("energy").number(), eb = b.at("result").at("energy").number();
  EXPECT_NEAR(eb, ea, 1e-12 * std::fabs(ea));
  ASSERT_EQ(a.at("levels").size(), b.at("levels").size());
  for (std::size_t i = 0; i < a.at("levels").size(); ++i) {
    const Json& la = a.at("levels").at(i);
    const Json& lb = b.at("levels").at(i);
    EXPECT_EQ(la.at("dofs").number(), lb.at("dofs").number());
    EXPECT_EQ(la.at("iterations").number(), lb.at("iterations").number());
    EXPECT_EQ(la.at("converged").boolean(), lb.at("converged").boolean());
  }
}

/// Key for key the same paths and values (the sources may differ).
void expect_same_values(const ConfigRecord& a, const ConfigRecord& b) {
  ASSERT_EQ(a.entries.size(), b.entries.size());
  for (std::size_t i = 0; i < a.entries.size(); ++i) {
    EXPECT_EQ(a.entries[i].dotted(), b.entries[i].dotted());
    EXPECT_TRUE(a.entries[i].value == b.entries[i].value) << a.entries[i].dotted();
  }
}

}  // namespace

TEST(PrintConfig, EveryShippedExampleGivesTheSameResultFromItsPrintedConfiguration) {
  int examples = 0;
  for (const auto& entry : fs::directory_iterator(test::kData)) {
    if (entry.path().extension() != ".toml") continue;
    const std::string name = entry.path().filename().string();
    SCOPED_TRACE(name);
    ++examples;
    const std::vector<std::string> sets{"mesh.levels=1"};
    const std::string copy = printed_copy(name, sets, name);
    expect_same_values(read_run_config(entry.path().string(), sets).effective, read_run_config(copy, {}).effective);
    // Examples that take minutes at level 1 (their header names the test
    // that runs them cheaper): the printed configuration is compared above.
    if (!test::declared_test(name).empty()) continue;
    const int status = test::declared_exit_status(name);
    expect_same_result(test::run_parameters(name, sets, status), test::run_parameters(copy, {}, status));
  }
  EXPECT_GE(examples, 10);
}

TEST(PrintConfig, SourcesAreMarked) {
  const std::string params = test::parameter_path("hertz_cylinder.toml");
  const RunConfig c = read_run_config(params, {"solver.tolerance=1e-9", "boundary.0.y=-0.01"});
  const std::string text = config_file_text(c);
  EXPECT_TRUE(ends_with(line_starting(text, "tolerance = 1e-09"), "# --set")) << text;
  EXPECT_TRUE(ends_with(line_starting(text, "y = -0.01"), "# --set")) << text;
  EXPECT_TRUE(ends_with(line_starting(text, "smoother = \"symmetric\""), "# default")) << text;
  EXPECT_TRUE(ends_with(line_starting(text, "first_level = 1"), "# default")) << text;
  // A key of the file names its line there.
  const std::string source = read_text(params);
  const auto at = source.find("type = \"signorini\"");
  ASSERT_NE(at, std::string::npos);
  const long line = 1 + std::count(source.begin(), source.begin() + at, '\n');
  EXPECT_TRUE(ends_with(line_starting(text, "type = \"signorini\""), fmt::format("# file:{}", line))) << text;
  // The mesh by its absolute path.
  const ConfigEntry* mesh = c.effective.find("mesh.file");
  ASSERT_NE(mesh, nullptr);
  const std::string& file = std::get<std::string>(mesh->value);
  EXPECT_TRUE(fs::path(file).is_absolute()) << file;
  EXPECT_TRUE(fs::exists(file)) << file;
  // The record by full dotted paths.
  ASSERT_NE(c.effective.find("boundary.0.y"), nullptr);
  EXPECT_EQ(c.effective.find("boundary.0.y")->source, KeySource::override);
  ASSERT_NE(c.effective.find("materials.body.young"), nullptr);
  EXPECT_EQ(c.effective.find("materials.body.young")->source, KeySource::file);
  ASSERT_NE(c.effective.find("solver.smoother"), nullptr);
  EXPECT_EQ(c.effective.find("solver.smoother")->source, KeySource::default_value);
  EXPECT_EQ(c.effective.find("solver.tolerance")->source, KeySource::override);
}

TEST(PrintConfig, ListEntriesAndMeshParametersKeepTheirPaths) {
  const RunConfig c = read_run_config(test::parameter_path("hertz_two_cylinders_files.toml"),
                                      {"contact.pair.0.search_distance=0.3", "body.1.parameters.ratio=3"});
  ASSERT_NE(c.effective.find("contact.pair.0.search_distance"), nullptr);
  EXPECT_EQ(c.effective.find("contact.pair.0.search_distance")->source, KeySource::override);
  EXPECT_EQ(c.effective.find("body.1.parameters.ratio")->source, KeySource::override);
  EXPECT_EQ(c.effective.find("body.1.parameters.side")->source, KeySource::file);
  // [[body]] size defaults to [mesh] size, shown as such.
  EXPECT_EQ(c.effective.find("body.0.size")->source, KeySource::default_value);
  const RunConfig back = read_run_config(write_file("two_bodies.toml", config_file_text(c)), {});
  expect_same_values(c.effective, back.effective);
  EXPECT_EQ(back.bodies.at(1).parameters.at("ratio"), 3.0);
}

TEST(PrintConfig, NumbersAndExpressionsRoundTripExactly) {
  const std::string text = "[problem]\ntype = \"elasticity\"\n[mesh]\nfile = \"" + test::kData +
                           "/cube.geo\"\nsize = 1.7976931348623157e308\nparameters = { h = 0.30000000000000004 }\n"
                           "[materials.body]\nyoung = 2.1e11\npoisson = 0.29999999999999999\n[[boundary]]\n"
                           "name = \"left\"\ntype = \"dirichlet\"\nx = 'sin(x) + (y)'\n"
                           "y = \"0.5*y\"\nz = -0.0\n"
                           "[load]\nbody_force = [1e-300, \"x^2\", 123456789]\n"
                           "[solver]\ntype = \"mg\"\ntolerance = 5e-324\n"
                           "[output]\nname = \"tab\\there \\u00e9 \\\\ \\\"q\\\"\"\n";
  const RunConfig a = read_run_config(write_file("numbers.toml", text), {});
  const RunConfig b = read_run_config(write_file("numbers_back.toml", config_file_text(a)), {});
  expect_same_values(a.effective, b.effective);
  EXPECT_EQ(b.mesh_size, 1.7976931348623157e308);
  EXPECT_EQ(b.geo_parameters.at("h"), 0.1 + 0.2);
  EXPECT_EQ(b.solver.tolerance, 5e-324);
  EXPECT_EQ(std::get<std::string>(*b.boundaries.at(0).components[0]), "sin(x) + (y)");
  EXPECT_EQ(std::get<std::string>(*b.boundaries.at(0).components[1]), "0.5*y");
  // Strings with quotes, backslashes, control characters and non-ASCII round-trip (expressions cannot hold them:
  // they are parsed where read).
  EXPECT_EQ(b.output_name, "tab\there \u00e9 \\ \"q\"");
  EXPECT_TRUE(std::signbit(std::get<double>(*b.boundaries.at(0).components[2])));
  EXPECT_EQ(std::get<double>(b.body_force.at(0)), 1e-300);
  EXPECT_EQ(std::get<std::string>(b.body_force.at(1)), "x^2");
  EXPECT_EQ(std::get<double>(b.body_force.at(2)), 123456789.0);
}

TEST(PrintConfig, SpecialDoublesAreTomlFloats) {
  const std::vector<double> values{std::numeric_limits<double>::infinity(),
                                   -std::numeric_limits<double>::infinity(),
                                   1e16,
                                   123456789.0,
                                   5e-324,
                                   1.0 / 3.0,
                                   -2.5e-8};
  ConfigRecord r;
  for (std::size_t i = 0; i < values.size(); ++i)
    r.entries.push_back({{{"s", false}, {fmt::format("k{}", i), false}}, KeyValue(values[i]), KeySource::file, 3});
  r.entries.push_back({{{"s", false}, {"nan", false}}, KeyValue(std::nan("")), KeySource::default_value, 0});
  std::istringstream in(config_as_toml(r));
  const toml::value parsed = toml::parse(in, "printed");
  for (std::size_t i = 0; i < values.size(); ++i) {
    const toml::value& v = parsed.at("s").at(fmt::format("k{}", i));
    ASSERT_TRUE(v.is_floating()) << i;
    EXPECT_EQ(std::memcmp(&v.as_floating(), &values[i], sizeof(double)), 0) << values[i];
  }
  EXPECT_TRUE(std::isnan(parsed.at("s").at("nan").as_floating()));
}

TEST(PrintConfig, CommandLinePrintsWithoutSolving) {
  const auto out = scratch_dir() / "not_written";
  fs::remove_all(out);
  const Shell s = contactmg(fmt::format("run '{}/hertz_cylinder.toml' --set mesh.levels=0 --print-config --output '{}'",
                                        test::kData, out.string()));
  EXPECT_EQ(s.status, 0) << s.err;
  EXPECT_FALSE(fs::exists(out));
  EXPECT_NE(s.out.find("levels = 0"), std::string::npos) << s.out;
  std::istringstream in(s.out);
  EXPECT_NO_THROW(toml::parse(in, "stdout"));
}

TEST(Help, OneKeyAPrefixAndAll) {
  const Shell one = contactmg("help solver.tolerance");
  EXPECT_EQ(one.status, 0) << one.err;
  EXPECT_NE(one.out.find("solver.tolerance"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("default 1e-08"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("range (0, 1)"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("energy-norm correction"), std::string::npos) << one.out;
  EXPECT_EQ(one.out.find("solver.type"), std::string::npos) << one.out;

  const Shell prefix = contactmg("help solver");
  EXPECT_EQ(prefix.status, 0);
  EXPECT_NE(prefix.out.find("solver.cycle"), std::string::npos);
  EXPECT_EQ(prefix.out.find("mesh.levels"), std::string::npos);
  // Entries of lists and user-chosen names match their patterns.
  EXPECT_NE(contactmg("help boundary.0.y").out.find("boundary.N.y"), std::string::npos);
  EXPECT_NE(contactmg("help materials.steel.young").out.find("materials.NAME.young"), std::string::npos);

  const Shell all = contactmg("help");
  EXPECT_EQ(all.status, 0);
  for (const KeyDecl& k : run_config_keys()) EXPECT_NE(all.out.find(k.path + "  ("), std::string::npos) << k.path;
}

TEST(Help, UnknownKeyExitsWithStatus2) {
  const Shell s = contactmg("help solver.tolerence");
  EXPECT_EQ(s.status, 2);
  EXPECT_NE(s.err.find("unknown parameter key 'solver.tolerence'"), std::string::npos) << s.err;
  EXPECT_NE(s.err.find("solver.tolerance"), std::string::npos) << s.err;  // the keys of [solver]
  EXPECT_EQ(contactmg("help nosuchsection").status, 2);
}

TEST(Help, DefaultsShownAreTheReadersAndTheStructs) {
  // Every default the reader used is the declared one (where one is declared).
  const RunConfig c = read_run_config(test::parameter_path("membrane_obstacle.toml"), {});
  for (const ConfigEntry& e : c.effective.entries) {
    if (e.source != KeySource::default_value) continue;
    const auto decls = matching_keys(run_config_keys(), e.dotted());
    ASSERT_EQ(decls.size(), 1u) << e.dotted();
    if (decls[0]->fallback) EXPECT_TRUE(*decls[0]->fallback == e.value) << e.dotted();
  }
  // SolverInput's member defaults (for code that builds a RunConfig itself) agree with the declarations.
  const SolverInput s;
  auto declared = [](const std::string& key) { return *matching_keys(run_config_keys(), key).at(0)->fallback; };
  EXPECT_EQ(std::get<double>(declared("solver.tolerance")), s.tolerance);
  EXPECT_EQ(std::get<long>(declared("solver.max_iterations")), s.max_iterations);
  EXPECT_EQ(std::get<long>(declared("solver.pre_smoothing")), s.pre_smoothing);
  EXPECT_EQ(std::get<long>(declared("solver.post_smoothing")), s.post_smoothing);
  EXPECT_EQ(std::get<std::string>(declared("solver.cycle")), s.cycle);
  EXPECT_EQ(std::get<std::string>(declared("solver.smoother")), s.smoother);
  EXPECT_EQ(std::get<std::string>(declared("solver.levels")), s.levels);
  EXPECT_EQ(std::get<long>(declared("solver.first_level")), s.first_level);
  EXPECT_EQ(std::get<bool>(declared("solver.nested")), s.nested);
  EXPECT_EQ(std::get<bool>(declared("solver.verbose")), s.verbose);
  EXPECT_EQ(std::get<long>(declared("solver.nonlinear_pre_smoothing")), s.nonlinear_pre_smoothing);
  EXPECT_EQ(std::get<long>(declared("solver.nonlinear_post_smoothing")), s.nonlinear_post_smoothing);
  EXPECT_EQ(std::get<std::string>(declared("solver.linear_correction")), s.linear_correction);
  EXPECT_EQ(std::get<long>(declared("solver.linear_steps")), s.linear_steps);
  EXPECT_EQ(std::get<double>(declared("solver.pdas_c")), s.pdas_c);
  EXPECT_EQ(std::get<double>(declared("solver.discretization_fraction")), s.discretization_fraction);
  EXPECT_EQ(std::get<std::string>(declared("mesh.tet_refinement")), RunConfig{}.tet_refinement);
  EXPECT_EQ(std::get<double>(declared("contact.search_distance")), ContactInput{}.search_distance);
  EXPECT_EQ(std::get<std::string>(declared("contact.pair.N.basis")), PairInput{}.basis);
  EXPECT_EQ(std::get<std::string>(declared("contact.pair.N.crosspoints")), PairInput{}.crosspoints);
  EXPECT_EQ(std::get<double>(declared("contact.pair.N.search_distance")), PairInput{}.search_distance);
}
