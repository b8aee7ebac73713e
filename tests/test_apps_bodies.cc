// Several bodies with one mesh file each through `contactmg run`: the
// file-per-body example reproduces the single-file one (same mesh, so the
// same answer), the naming rule (qualified, ambiguous names), per-body
// materials, the errors (a body's missing file, different cell types, [mesh]
// file beside [[body]]), the report's bodies and one XDMF grid per body.
#include <gtest/gtest.h>
#include <unistd.h>  // getpid

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/json.hh"
#include "apps/parameters.hh"
#include "apps/run_command.hh"
#include "test_apps_run.hh"

using namespace cmg::apps;
namespace fs = std::filesystem;

namespace {

using test::kData;

fs::path scratch_dir() {
  const auto dir = fs::temp_directory_path() / "contactmg_test_bodies";
  fs::create_directories(dir);
  return dir;
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

/// data/hertz_two_cylinders_files.toml with `from` replaced by `to`, written
/// to the scratch directory (file names made absolute).
std::string variant(const std::string& from, const std::string& to, const std::string& name) {
  std::string text = read_text(kData + "/hertz_two_cylinders_files.toml");
  for (std::size_t p = 0; (p = text.find("file = \"hertz_", p)) != std::string::npos; p += 10)
    text.replace(p, 8, "file = \"" + kData + "/");
  if (!from.empty()) {
    const auto p = text.find(from);
    EXPECT_NE(p, std::string::npos) << from;
    if (p != std::string::npos) text.replace(p, from.size(), to);
  }
  const auto file = scratch_dir() / name;
  std::ofstream(file) << text;
  return file.string();
}

std::size_t count(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t p = 0; (p = text.find(what, p)) != std::string::npos; p += what.size()) ++n;
  return n;
}

}  // namespace

// hertz_disc_body.geo builds each half disc exactly as hertz_two_cylinders.geo
// does, so both runs solve the same discrete problem (numbered differently):
// energy and peak pressure agree to the solver tolerance.
TEST(AppsBodies, FilePerBodyReproducesSingleFile) {
  const std::vector<std::string> sets = {"mesh.levels=2"};
  const Json one = test::run_parameters("hertz_two_cylinders.toml", sets);
  const Json two = test::run_parameters("hertz_two_cylinders_files.toml", sets);
  const Json& c1 = one.at("result").at("contact");
  const Json& c2 = two.at("result").at("contact");
  const double e1 = one.at("result").at("energy").number(), e2 = two.at("result").at("energy").number();
  const double p1 = c1.at("max_pressure").number(), p2 = c2.at("max_pressure").number();
  std::printf("single file: energy %.12e, p_max %.12e; file per body: energy %.12e, p_max %.12e\n", e1, p1, e2, p2);
  EXPECT_NEAR(e2, e1, 1e-8 * std::fabs(e1));
  EXPECT_NEAR(p2, p1, 1e-8 * p1);
  EXPECT_EQ(c1.at("active_nodes").number(), c2.at("active_nodes").number());
  EXPECT_NEAR(c2.at("total_force").at(1).number(), c1.at("total_force").at(1).number(),
              1e-8 * std::fabs(c1.at("total_force").at(1).number()));
  // The report lists the bodies with the same sizes (finest level).
  const Json& b1 = one.at("bodies");
  const Json& b2 = two.at("bodies");
  ASSERT_EQ(b2.size(), 2u);
  ASSERT_EQ(b1.size(), 2u);
  EXPECT_EQ(b2.at(0).at("name").string(), "upper");
  EXPECT_NE(b2.at(1).at("file").string().find("hertz_disc_body.geo"), std::string::npos);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_EQ(b2.at(k).at("nodes").number(), b1.at(k).at("nodes").number());
    EXPECT_EQ(b2.at(k).at("cells").number(), b1.at(k).at("cells").number());
  }
}

TEST(AppsBodies, AmbiguousNameListsCandidates) {
  const std::string e =
      test::input_error_of(variant("slave = \"upper/contact\"", "slave = \"contact\"", "ambiguous.toml"), {});
  EXPECT_NE(e.find("ambiguous"), std::string::npos) << e;
  EXPECT_NE(e.find("lower/contact, upper/contact"), std::string::npos) << e;
  EXPECT_NE(e.find("contact.pair[0]"), std::string::npos) << e;
  const std::string u =
      test::input_error_of(variant("name = \"lower/flat\"", "name = \"flat\"", "ambiguous_bc.toml"), {});
  EXPECT_NE(u.find("lower/flat, upper/flat"), std::string::npos) << u;
}

TEST(AppsBodies, UnknownQualifiedName) {
  const std::string e =
      test::input_error_of(variant("master = \"lower/contact\"", "master = \"lower/kontakt\"", "unknown.toml"), {});
  EXPECT_NE(e.find("lower/kontakt"), std::string::npos) << e;
}

TEST(AppsBodies, MissingFileOfOneBodyIsNamed) {
  const std::string text = read_text(variant("", "", "base.toml"));
  std::string t = text;
  const auto p = t.rfind("hertz_disc_body.geo");
  t.replace(p, std::string("hertz_disc_body.geo").size(), "no_such_body.geo");
  const auto file = scratch_dir() / "missing2.toml";
  std::ofstream(file) << t;
  const std::string m = test::input_error_of(file.string(), {}, (scratch_dir() / "missing2_out").string());
  EXPECT_NE(m.find("no_such_body.geo"), std::string::npos) << m;
  EXPECT_NE(m.find("body 'lower'"), std::string::npos) << m;
  EXPECT_NE(m.find("does not exist"), std::string::npos) << m;
}

TEST(AppsBodies, DifferentCellTypesRejected) {
  const auto file = scratch_dir() / "mixed.toml";
  std::ofstream(file) << "[problem]\ntype = \"elasticity\"\n[[body]]\nname = \"tri\"\nfile = \"" << kData
                      << "/square.geo\"\n[[body]]\nname = \"quad\"\nfile = \"" << kData
                      << "/square_quad.geo\"\n[materials.default]\nyoung = 1.0\npoisson = 0.3\n";
  const std::string e = test::input_error_of(file.string(), {});
  EXPECT_NE(e.find("same cell type"), std::string::npos) << e;
  EXPECT_NE(e.find("square.geo"), std::string::npos) << e;
  EXPECT_NE(e.find("square_quad.geo"), std::string::npos) << e;
}

TEST(AppsBodies, MeshFileBesideBodiesRejected) {
  const std::string e =
      test::input_error_of(variant("[mesh]\n", "[mesh]\nfile = \"hertz_two_cylinders.geo\"\n", "both.toml"), {});
  EXPECT_NE(e.find("[[body]]"), std::string::npos) << e;
  const std::string m =
      test::input_error_of(variant("material = \"upper_steel\"", "material = \"brass\"", "no_material.toml"), {});
  EXPECT_NE(m.find("brass"), std::string::npos) << m;
  EXPECT_NE(m.find("body[0]"), std::string::npos) << m;
}

// A stiffer upper body (its own material by the body key) carries a larger
// force for the same prescribed displacement.
TEST(AppsBodies, PerBodyMaterial) {
  const Json soft = test::run_parameters("hertz_two_cylinders_files.toml", {"mesh.levels=1"});
  const Json stiff =
      test::run_parameters("hertz_two_cylinders_files.toml", {"mesh.levels=1", "materials.upper_steel.young=3.0"});
  const double f0 = soft.at("result").at("contact").at("total_force").at(1).number();
  const double f1 = stiff.at("result").at("contact").at("total_force").at(1).number();
  EXPECT_GT(std::fabs(f1), 1.2 * std::fabs(f0));
}

TEST(AppsBodies, XdmfHasOneGridPerBody) {
  const auto dir = scratch_dir() / "xdmf";
  fs::remove_all(dir);
  test::run_parameters("hertz_two_cylinders_files.toml", {"mesh.levels=1"}, 0, dir.string());
  const std::string x = read_text(dir / "hertz_two_cylinders_files.xdmf");
  EXPECT_EQ(count(x, "CollectionType=\"Spatial\""), 1u) << x;
  EXPECT_EQ(count(x, "GridType=\"Uniform\""), 2u) << x;
  EXPECT_NE(x.find("<Grid Name=\"upper\""), std::string::npos);
  EXPECT_NE(x.find("<Grid Name=\"lower\""), std::string::npos);
  EXPECT_EQ(count(x, "Name=\"contact_pressure\""), 2u);
  EXPECT_EQ(count(x, "Name=\"displacement\""), 2u);
  EXPECT_TRUE(fs::exists(dir / "hertz_two_cylinders_files.h5"));
  // The single-file example is split by its connected bodies, too.
  test::run_parameters("hertz_two_cylinders.toml", {"mesh.levels=1"}, 0, dir.string());
  const std::string y = read_text(dir / "hertz_two_cylinders.xdmf");
  EXPECT_EQ(count(y, "GridType=\"Uniform\""), 2u) << y;
  // A one-body mesh stays one Uniform grid.
  test::run_parameters("square.toml", {}, 0, dir.string());
  const std::string z = read_text(dir / "square.xdmf");
  EXPECT_EQ(count(z, "GridType=\"Uniform\""), 1u);
  EXPECT_EQ(count(z, "Collection"), 0u);
}

// One volume ("body") meshed as two pieces that do not share their nodes on
// x = 1 (two surfaces, Geometry.AutoCoherence = 0): the run used to solve two
// decoupled halves silently. No [[contact.pair]] couples the coincident nodes
// there, so it is an input error naming both node tags and the point; with
// the two sides glued by a pair the same mesh is accepted.
TEST(AppsBodies, CoincidentNodesOfUncoupledBodiesAreAnInputError) {
  const auto dir = fs::temp_directory_path() / ("contactmg_test_bodies_slit_" + std::to_string(getpid()));
  fs::create_directories(dir);
  const auto geo = dir / "split_square.geo";
  std::ofstream(geo) << "Geometry.AutoCoherence = 0;\n"
                        "Point(1) = {0, 0, 0}; Point(2) = {1, 0, 0}; Point(3) = {1, 1, 0}; Point(4) = {0, 1, 0};\n"
                        "Point(5) = {1, 0, 0}; Point(6) = {2, 0, 0}; Point(7) = {2, 1, 0}; Point(8) = {1, 1, 0};\n"
                        "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
                        "Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};\n"
                        "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
                        "Curve Loop(2) = {5, 6, 7, 8}; Plane Surface(2) = {2};\n"
                        "Transfinite Curve{1:8} = 3; Transfinite Surface{1, 2};\n"
                        "Physical Curve(\"left\", 1) = {4}; Physical Curve(\"right\", 2) = {6};\n"
                        "Physical Curve(\"cut_left\", 3) = {2}; Physical Curve(\"cut_right\", 4) = {8};\n"
                        "Physical Surface(\"body\", 1) = {1, 2};\n";
  const std::string problem = "[problem]\ntype = \"elasticity\"\n[mesh]\nfile = \"" + geo.string() +
                              "\"\nlevels = 1\n[materials.default]\nyoung = 1.0\npoisson = 0.3\n"
                              "[[boundary]]\nname = \"left\"\ntype = \"dirichlet\"\nx = 0.0\ny = 0.0\n"
                              "[[boundary]]\nname = \"right\"\ntype = \"dirichlet\"\nx = 0.1\ny = 0.0\n";
  const auto split = dir / "split.toml";
  std::ofstream(split) << problem;
  const std::string e = test::input_error_of(split.string(), {});
  EXPECT_NE(e.find("split_square.geo"), std::string::npos) << e;
  EXPECT_NE(e.find("coincide at (1, "), std::string::npos) << e;
  EXPECT_NE(e.find("no [[contact.pair]] couples"), std::string::npos) << e;
  EXPECT_NE(e.find("node "), std::string::npos) << e;

  const auto glued = dir / "glued.toml";
  std::string coupled = problem;  // pairs are read by the contact problem types
  coupled.replace(coupled.find("elasticity"), 10, "signorini");
  std::ofstream(glued) << coupled
                       << "[[contact.pair]]\nslave = \"cut_right\"\nmaster = \"cut_left\"\ntype = \"glued\"\n";
  test::run_parameters(glued.string(), {});  // exit status 0
}
