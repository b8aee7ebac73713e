// Parameter files: unknown keys, wrong types and missing keys are errors
// that name the file, the line and the key; --set overrides work.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "apps/json.hh"
#include "apps/parameters.hh"
#include "apps/run_config.hh"

using namespace cmg::apps;

namespace {

std::string write_file(const std::string& name, const std::string& text) {
  // One per process: CTest runs the test cases of this file in parallel, and they share file names.
  const auto dir = std::filesystem::temp_directory_path() / ("contactmg_test_parameters_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const auto path = dir / name;
  std::ofstream(path) << text;
  return path.string();
}

const char* kValid = R"(
[problem]
type = "elasticity"
[mesh]
file = "cube.geo"
levels = 1
[materials.body]
young = 100.0
poisson = 0.3
[[boundary]]
name = "left"
type = "dirichlet"
x = 0.0
z = "0.1*y"
[solver]
type = "mg"
tolerance = 1e-9
)";

std::string error_of(const std::string& file, const std::vector<std::string>& sets = {}) {
  try {
    read_run_config(file, sets);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Parameters, ValidFileIsRead) {
  auto f = write_file("valid.toml", kValid);
  RunConfig c = read_run_config(f, {});
  EXPECT_EQ(c.problem, "elasticity");
  EXPECT_EQ(c.levels, 1);
  EXPECT_EQ(c.solver.type, "mg");
  EXPECT_DOUBLE_EQ(c.solver.tolerance, 1e-9);
  ASSERT_EQ(c.boundaries.size(), 1u);
  ASSERT_EQ(c.boundaries[0].components.size(), 3u);
  EXPECT_TRUE(c.boundaries[0].components[0].has_value());
  EXPECT_FALSE(c.boundaries[0].components[1].has_value());
  EXPECT_EQ(std::get<std::string>(*c.boundaries[0].components[2]), "0.1*y");
  EXPECT_EQ(std::filesystem::path(c.mesh_file).filename(), "cube.geo");
}

TEST(Parameters, OverridesApply) {
  auto f = write_file("valid2.toml", kValid);
  RunConfig c = read_run_config(f, {"mesh.levels=3", "solver.type=mg-cg", "solver.tolerance=1e-6"});
  EXPECT_EQ(c.levels, 3);
  EXPECT_EQ(c.solver.type, "mg-cg");
  EXPECT_DOUBLE_EQ(c.solver.tolerance, 1e-6);
}

TEST(Parameters, OverridesAddressListEntriesByIndex) {
  auto f = write_file("valid3.toml", kValid);
  RunConfig c = read_run_config(f, {"boundary.0.name=right", "boundary.0.x=0.5"});
  ASSERT_EQ(c.boundaries.size(), 1u);
  EXPECT_EQ(c.boundaries[0].name, "right");
  EXPECT_EQ(std::get<double>(*c.boundaries[0].components[0]), 0.5);
  const std::string not_indexed = error_of(f, {"boundary.type=neumann"});
  EXPECT_NE(not_indexed.find("'boundary' is a list of [[boundary]] entries"), std::string::npos) << not_indexed;
  EXPECT_NE(not_indexed.find("boundary.0.type"), std::string::npos) << not_indexed;
  const std::string out_of_range = error_of(f, {"boundary.1.type=neumann"});
  EXPECT_NE(out_of_range.find("has 1 entries"), std::string::npos) << out_of_range;
  // An index beyond size_t was std::stoul's std::out_of_range (exit 3), now the same input error.
  const std::string huge = error_of(f, {"boundary.99999999999999999999999.type=neumann"});
  EXPECT_NE(huge.find("has 1 entries"), std::string::npos) << huge;
}

// toml11 3.7 read out of its buffer on invalid UTF-8 inside any kind of string
// (fuzz_parameters: a heap-buffer-overflow in parse_ml_literal_string); the
// reader refuses non-UTF-8 files and --set arguments before toml11 sees them.
TEST(Parameters, InvalidUtf8IsAnInputError) {
  const std::string bad = "\xE9";  // Latin-1 e-acute
  for (const std::string& value :
       {"\"" + bad + "\"", "'" + bad + "'", "\"\"\"" + bad + "\"\"\"", "'''x" + bad + "'''"}) {
    auto f = write_file("utf8.toml", std::string(kValid) + "[output]\nname = " + value + "\n");
    const std::string e = error_of(f);
    EXPECT_NE(e.find("utf8.toml:19: not UTF-8 (byte 0xE9 at column"), std::string::npos) << value << ": " << e;
  }
  // Overlong, surrogate, beyond U+10FFFF, truncated: refused anywhere, comments too.
  for (const char* seq : {"\xC0\xAF", "\xED\xA0\x80", "\xF4\x90\x80\x80", "\xE2\x82"}) {
    auto f = write_file("utf8_comment.toml", std::string("# ") + seq + "\n" + kValid);
    EXPECT_NE(error_of(f).find("utf8_comment.toml:1: not UTF-8 (byte 0x"), std::string::npos) << error_of(f);
  }
  auto ok = write_file("utf8_ok.toml",
                       std::string(kValid) + "[output]\nname = \"r\xC3\xA9sultat_\xE2\x82\xAC_\xF0\x9F\x98\x80\"\n");
  EXPECT_EQ(read_run_config(ok, {}).output_name, "r\xC3\xA9sultat_\xE2\x82\xAC_\xF0\x9F\x98\x80");
  const std::string set = error_of(ok, {"output.name='''" + bad + "'''"});
  EXPECT_NE(set.find("--set: the argument is not UTF-8 (byte 0xE9 at offset 15)"), std::string::npos) << set;
}

TEST(Parameters, UnknownKeyNamesFileLineAndKey) {
  std::string text = kValid;
  text += "tolerence = 1e-3\n";  // typo, inside [solver], line 18
  auto f = write_file("unknown.toml", text);
  const std::string e = error_of(f);
  EXPECT_NE(e.find("unknown.toml:18"), std::string::npos) << e;
  EXPECT_NE(e.find("solver.tolerence"), std::string::npos) << e;
  // The hint is the declared keys of the section (not those the file happens to have) and the nearest of them.
  EXPECT_NE(e.find("did you mean 'tolerance'?"), std::string::npos) << e;
  EXPECT_NE(e.find("max_iterations"), std::string::npos) << e;
  EXPECT_NE(e.find("pre_smoothing"), std::string::npos) << e;
  // An entry of a [[...]] list gets the keys of its entries; a word far from all gets no guess.
  const std::string b = error_of(f, {"boundary.0.tracton=[1, 0]"});
  EXPECT_NE(b.find("did you mean 'traction'?"), std::string::npos) << b;
  EXPECT_NE(b.find("the keys of [boundary[0]]: flux, name, path, rotation_angle, rotation_axis, rotation_centre, "
                   "traction, type, value, x, y, z"),
            std::string::npos)
      << b;
  const std::string far = error_of(f, {"solver.zzzzzz=1"});
  EXPECT_EQ(far.find("did you mean"), std::string::npos) << far;
  EXPECT_NE(far.find("--set solver.zzzzzz=1: unknown key"), std::string::npos) << far;
}

// An expression that does not parse is refused where it is read: the message names the file and line of the key
// (or the --set that gave it), the key and the parser's reason.
TEST(Parameters, ExpressionErrorsNameTheLineOrTheOverride) {
  std::string text = kValid;
  text += "[load]\nbody_force = [0.0, \"x+*2\", 1.0]\n";  // lines 18-19
  auto f = write_file("bad_expression.toml", text);
  const std::string e = error_of(f);
  EXPECT_NE(e.find("bad_expression.toml:19: 'load.body_force'"), std::string::npos) << e;
  EXPECT_NE(e.find("x+*2"), std::string::npos) << e;
  const std::string o = error_of(write_file("ok_expression.toml", kValid), {"boundary.0.z=\"sin(\""});
  EXPECT_NE(o.find("--set boundary.0.z=\"sin(\": 'boundary[0].z'"), std::string::npos) << o;
}

TEST(Parameters, WrongTypeNamesFileLineAndKey) {
  std::string text = kValid;
  text.replace(text.find("levels = 1"), 10, "levels = \"two\"");
  auto f = write_file("wrongtype.toml", text);
  const std::string e = error_of(f);
  EXPECT_NE(e.find("wrongtype.toml:6"), std::string::npos) << e;
  EXPECT_NE(e.find("mesh.levels"), std::string::npos) << e;
  EXPECT_NE(e.find("integer"), std::string::npos) << e;
}

TEST(Parameters, MissingRequiredKey) {
  std::string text = kValid;
  text.replace(text.find("file = \"cube.geo\""), 17, "");
  auto f = write_file("missing.toml", text);
  const std::string e = error_of(f);
  EXPECT_NE(e.find("missing.toml"), std::string::npos) << e;
  EXPECT_NE(e.find("mesh.file"), std::string::npos) << e;
}

TEST(Parameters, BadMaterialValues) {
  std::string text = kValid;
  text.replace(text.find("poisson = 0.3"), 13, "poisson = 0.5");
  const std::string e = error_of(write_file("nu.toml", text));
  EXPECT_NE(e.find("nu.toml:9"), std::string::npos) << e;
  EXPECT_NE(e.find("poisson"), std::string::npos) << e;
  text = kValid;
  text.replace(text.find("young = 100.0"), 13, "young = -1.0");
  const std::string e2 = error_of(write_file("young.toml", text));
  EXPECT_NE(e2.find("young"), std::string::npos) << e2;
}

TEST(Parameters, SyntaxErrorAndMissingFile) {
  const std::string e = error_of(write_file("syntax.toml", "[mesh\nfile = 1\n"));
  EXPECT_NE(e.find("syntax.toml"), std::string::npos) << e;
  const std::string e2 = error_of("/nonexistent/params.toml");
  EXPECT_NE(e2.find("/nonexistent/params.toml"), std::string::npos) << e2;
}

TEST(Parameters, InvalidChoice) {
  auto f = write_file("choice.toml", kValid);
  const std::string e = error_of(f, {"solver.type=tnmg"});
  EXPECT_NE(e.find("solver.type"), std::string::npos) << e;
  EXPECT_NE(e.find("tnmg"), std::string::npos) << e;
}

TEST(Json, DumpsNestedObjects) {
  Json j = Json::object();
  j["a"] = 1;
  j["b"]["c"] = "x\"y";
  j["h"] = Json(std::vector<double>{1.0, 0.5});
  j["l"].push_back(Json(true));
  const std::string s = j.dump(0);
  EXPECT_EQ(s, "{\"a\":1,\"b\":{\"c\":\"x\\\"y\"},\"h\":[1, 0.5],\"l\":[true]}\n");
}

// Values that would switch something off or run away silently are refused
// with the key (issue: negative search distances, 64-bit counts cut to int).
TEST(Parameters, SearchDistancesAndCountsAreBounded) {
  const std::string hertz = std::string(CONTACTMG_DATA_DIR) + "/hertz_cylinder.toml";
  const std::string pairs = std::string(CONTACTMG_DATA_DIR) + "/hertz_two_cylinders.toml";
  auto expect_refused = [](const std::string& file, const std::string& set, const std::string& key) {
    const std::string e = error_of(file, {set});
    EXPECT_NE(e.find(key), std::string::npos) << set << ": " << e;
    EXPECT_NE(e.find("must"), std::string::npos) << set << ": " << e;
  };
  expect_refused(hertz, "contact.search_distance=-0.3", "search_distance");
  expect_refused(hertz, "contact.search_distance=0", "search_distance");
  expect_refused(pairs, "contact.pair.0.search_distance=-0.3", "search_distance");
  expect_refused(hertz, "solver.pre_smoothing=4294967298", "pre_smoothing");
  expect_refused(hertz, "solver.post_smoothing=101", "post_smoothing");
  expect_refused(hertz, "solver.nonlinear_pre_smoothing=4294967297", "nonlinear_pre_smoothing");
  expect_refused(hertz, "solver.linear_steps=4294967297", "linear_steps");
  expect_refused(hertz, "solver.max_iterations=4294967297", "max_iterations");
  expect_refused(hertz, "mesh.levels=4294967297", "levels");
  EXPECT_EQ(error_of(hertz, {"contact.search_distance=0.5", "solver.pre_smoothing=100"}), "");
}

// A level study that starts past the finest level is refused (it solved the
// finest level alone, saying nothing); starting at the finest level is allowed.
TEST(Parameters, ALevelStudyStartingPastTheFinestLevelIsRefused) {
  const std::string hertz = std::string(CONTACTMG_DATA_DIR) + "/hertz_cylinder.toml";
  const std::string e = error_of(hertz, {"mesh.levels=2", "solver.levels=all", "solver.first_level=3"});
  EXPECT_NE(e.find("'solver.first_level': level 3 does not exist: mesh.levels = 2 gives levels 0..2"),
            std::string::npos)
      << e;
  EXPECT_EQ(error_of(hertz, {"mesh.levels=2", "solver.levels=all", "solver.first_level=2"}), "");
  EXPECT_EQ(error_of(hertz, {"mesh.levels=0", "solver.levels=all"}), "");  // the default first level, 1: level 0
}

TEST(Parameters, RepeatedBoundaryEntriesAndPathsAsOutputNamesAreRefused) {
  std::string twice = kValid;
  twice += "[[boundary]]\nname = \"left\"\ntype = \"dirichlet\"\ny = 0.0\n";
  const std::string e = error_of(write_file("twice.toml", twice));
  EXPECT_NE(e.find("a second dirichlet entry for the boundary 'left'"), std::string::npos) << e;
  EXPECT_NE(e.find("boundary[0]"), std::string::npos) << e;  // names the first entry
  std::string mixed = kValid;                                // dirichlet x and a traction on one boundary: allowed
  mixed += "[[boundary]]\nname = \"left\"\ntype = \"neumann\"\ntraction = [0.0, 1.0, 0.0]\n";
  EXPECT_EQ(error_of(write_file("mixed.toml", mixed)), "");
  // A traction on a component the same boundary's Dirichlet data fix (x and z of 'left') would act on fixed dofs
  // only: refused, naming the component and both entries.
  for (const char* traction : {"[0.0, 1.0, 2.0]", "[1.0]"}) {
    std::string ignored = kValid;
    ignored += std::string("[[boundary]]\nname = \"left\"\ntype = \"neumann\"\ntraction = ") + traction + "\n";
    const std::string n = error_of(write_file("ignored.toml", ignored));
    EXPECT_NE(n.find("would be ignored"), std::string::npos) << n;
    EXPECT_NE(n.find(traction[1] == '1' ? "component x" : "component z"), std::string::npos) << n;
    EXPECT_NE(n.find("boundary[0]"), std::string::npos) << n;
  }
  const auto f = write_file("valid.toml", kValid);
  for (const char* name : {"../../x", "a/b", ".."}) {
    const std::string o = error_of(f, {std::string("output.name=") + name});
    EXPECT_NE(o.find("is a path"), std::string::npos) << name << ": " << o;
  }
}

TEST(Parameters, InfiniteValuesOnlyWhereTheDefaultIsInfinite) {
  const auto f = write_file("valid.toml", kValid);
  for (const char* set : {"mesh.size=inf", "materials.body.young=inf", "solver.tolerance=inf"})
    EXPECT_NE(error_of(f, {set}).find("must"), std::string::npos) << set;
  const std::string hertz = std::string(CONTACTMG_DATA_DIR) + "/hertz_sphere.toml";
  EXPECT_EQ(error_of(hertz, {"verification.hertz.counter_radius=inf"}), "");  // a flat counter-body
}
