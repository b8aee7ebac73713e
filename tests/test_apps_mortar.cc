// Two bodies on non-matching meshes through `contactmg run` (mortar issue): what is about the command line and
// parameter files. Asserted: the shipped two-body Hertz file runs and meets its header's check (p_max within 3 % of
// p0); bad [[contact.pair]] input (unknown or wrong-dimension surfaces, interior or folded facets, the standard
// basis for contact, a body held by contact only) is an InputError naming the file, the line or the key; surfaces
// that never meet are an input error; a three-beam leaf spring converges with multigrid rates; a glued
// non-matching interface converges with optimal L2 and energy orders (dual and standard basis, 2D and 3D); with a
// rigid obstacle beside a mortar pair TNNMG and the active-set method agree on the energy, which the obstacle raises.
// The patch tests, two-body Hertz on every level and the glued V-cycle rate study run through the library
// (contact::ContactProblem) in test_contact_mortar_problem.cc.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "apps/json.hh"
#include "apps/parameters.hh"
#include "apps/run_command.hh"
#include "test_apps_run.hh"

using namespace cmg::apps;
namespace fs = std::filesystem;

namespace {

using test::kData;

Json run_file(const std::string& file, std::vector<std::string> sets) {
  return test::run_parameters(file, std::move(sets));
}

/// Writes a generated parameter file into the tests' scratch folder.
std::string write_parameters(const std::string& name, const std::string& text) {
  const auto file = fs::temp_directory_path() / "contactmg_test_mortar" / name;
  fs::create_directories(file.parent_path());
  std::ofstream(file) << text;
  return file.string();
}

}  // namespace

// The shipped two-body example through the command line: it converges and p_max is within 3 % of Hertz's p0 (the
// check its header names). The two-body problems themselves (patch tests, two-body Hertz on every level, the glued
// V-cycle rate) run through the library in test_contact_mortar_problem.cc.
TEST(TwoBodyHertz, CylindersFileRunsThroughTheCommandLine) {
  const Json r = run_file(kData + "/hertz_two_cylinders.toml", {});
  EXPECT_TRUE(r.at("converged").boolean());
  const Json& c = r.at("result").at("contact");
  const double F = c.at("total_force").at(1).number();
  const double Estar = 1.0 / (2 * (1 - 0.3 * 0.3)), R = 0.5;
  const double a = std::sqrt(4 * F * R / (M_PI * Estar)), p0 = 2 * F / (M_PI * a);
  std::printf("two cylinders (contactmg run): %g iterations, F %.6g, p_max / p0 %.4f\n",
              r.at("levels").at(0).at("iterations").number(), F, c.at("max_pressure").number() / p0);
  EXPECT_GT(c.at("active_nodes").number(), 0);
  EXPECT_NEAR(c.at("max_pressure").number(), p0, 0.03 * p0);
}

namespace {
std::string variant_of_two_cylinders(const std::string& from, const std::string& to, const std::string& name) {
  std::ifstream in(kData + "/hertz_two_cylinders.toml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find(from), from.size(), to);
  text.replace(text.find("file = \"hertz_two_cylinders.geo\""), 32, "file = \"" + kData + "/hertz_two_cylinders.geo\"");
  return write_parameters(name, text);
}
}  // namespace

TEST(MortarBadInput, UnknownSlaveBoundaryIsNamed) {
  const std::string message = test::input_error_of(
      variant_of_two_cylinders("slave = \"upper_contact\"", "slave = \"upper_kontakt\"", "bad_slave.toml"),
      {"mesh.levels=1"});
  EXPECT_NE(message.find("upper_kontakt"), std::string::npos) << message;
  EXPECT_NE(message.find("bad_slave.toml"), std::string::npos) << message;
}

TEST(MortarBadInput, StandardBasisForContactIsRefusedWithTheLine) {
  const std::string message =
      test::input_error_of(variant_of_two_cylinders("type = \"contact\"", "type = \"contact\"\nbasis = \"standard\"",
                                                    "standard_contact.toml"),
                           {"mesh.levels=1"});
  EXPECT_NE(message.find("standard_contact.toml:38"), std::string::npos) << message;
  EXPECT_NE(message.find("basis"), std::string::npos) << message;
  EXPECT_NE(message.find("one box per slave node"), std::string::npos) << message;

  const std::string unknown = test::input_error_of(
      variant_of_two_cylinders("type = \"contact\"", "type = \"contact\"\nbasis = \"lagrange\"", "unknown_basis.toml"),
      {"mesh.levels=1"});
  EXPECT_NE(unknown.find("unknown_basis.toml:38"), std::string::npos) << unknown;
  EXPECT_NE(unknown.find("'lagrange' is not one of: dual, standard"), std::string::npos) << unknown;
}

// Surfaces that never meet would constrain nothing (the bodies would pass through each other with exit 0): an
// input error naming the file, the pair and the search distance.
TEST(MortarBadInput, SurfacesThatNeverMeetAreAnInputError) {
  const std::string message = test::input_error_of(
      variant_of_two_cylinders("master = \"lower_contact\"", "master = \"lower_bottom\"", "apart.toml"),
      {"mesh.levels=1"});
  EXPECT_NE(message.find("apart.toml"), std::string::npos) << message;
  EXPECT_NE(message.find("never come within the search distance 0.2"), std::string::npos) << message;
}

// A stack of three bodies in contact (two mortar pairs): monotone and
// convergent with a multigrid rate, both interfaces active.
TEST(MultiBody, LeafSpringOfThreeBeams) {
  Json r = run_file(kData + "/leaf_spring.toml", {"mesh.levels=2", "solver.levels=all"});
  const Json& levels = r.at("levels");
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const Json& l = levels.at(i);
    std::printf("leaf spring: level %g, %g dofs, %g iterations, rate %.3f, active nodes %g\n", l.at("level").number(),
                l.at("dofs").number(), l.at("iterations").number(), l.at("rate").number(),
                l.at("active_nodes").number());
    EXPECT_EQ(l.at("energy_increases").number(), 0);
    EXPECT_LE(l.at("rate").number(), 0.4);
  }
  EXPECT_GT(r.at("result").at("contact").at("active_nodes").number(), 100);
}

// Optimal convergence across a glued non-matching interface, dual and
// standard multiplier basis: in 2D u = (sin(pi x) sin(pi y), 0) on the unit
// square of two glued parts (3 and 7 divisions), levels 1-4; in 3D u =
// (sin(pi x) sin(pi y) sin(pi z), 0, 0) on the unit cube of two glued hex
// blocks (2 and 3 divisions, to stay small), levels 0-3; the body force that
// makes it exact, u = 0 on the boundary (the interface rim nodes on it carry
// no multiplier). L2 order 2 and energy order 1 (+-0.15) at the last step.
namespace {

/// The manufactured glued problem's parameter file (levels = 1).
std::string glued_manufactured_file(int dim, const std::string& basis) {
  const double lambda = 0.3 / (1.3 * 0.4), mu = 1.0 / 2.6;
  const std::string pi2 = "pi^2*";
  std::string t = "[problem]\ntype = \"signorini\"\n[mesh]\nfile = \"" + kData + "/glued_blocks_" +
                  std::to_string(dim) + "d.geo\"\nlevels = 1\n";
  if (dim == 3) t += "parameters = { recombine = 1, N = 2, M = 3 }\n";
  t += "[materials.default]\nyoung = 1.0\npoisson = 0.3\n";
  std::vector<std::string> outer = {"left", "right", "bottom", "top"};
  if (dim == 3) outer.insert(outer.end(), {"front", "back"});
  for (const auto& b : outer) {
    t += "[[boundary]]\nname = \"" + b + "\"\ntype = \"dirichlet\"\nx = 0.0\ny = 0.0\n";
    if (dim == 3) t += "z = 0.0\n";
  }
  if (dim == 2) {
    // -div sigma = -(lambda + mu) grad div u - mu laplace u.
    t += "[load]\nbody_force = [\"" + pi2 + std::to_string(lambda + 3 * mu) + "*sin(pi*x)*sin(pi*y)\", \"-" + pi2 +
         std::to_string(lambda + mu) + "*cos(pi*x)*cos(pi*y)\"]\n";
  } else {
    t += "[load]\nbody_force = [\"" + pi2 + std::to_string(lambda + 4 * mu) + "*sin(pi*x)*sin(pi*y)*sin(pi*z)\", \"-" +
         pi2 + std::to_string(lambda + mu) + "*cos(pi*x)*cos(pi*y)*sin(pi*z)\", \"-" + pi2 +
         std::to_string(lambda + mu) + "*cos(pi*x)*sin(pi*y)*cos(pi*z)\"]\n";
  }
  t += "[[contact.pair]]\nslave = \"upper_interface\"\nmaster = \"lower_interface\"\ntype = \"glued\"\n"
       "crosspoints = \"remove\"\nbasis = \"" +
       basis + "\"\n[solver]\ntype = \"tnnmg\"\ntolerance = " + (dim == 2 ? "1e-12" : "1e-10") +
       "\nmax_iterations = 300\n[verification]\n";
  if (dim == 2)
    t += "exact = [\"sin(pi*x)*sin(pi*y)\", \"0\"]\n"
         "gradient = [\"pi*cos(pi*x)*sin(pi*y)\", \"pi*sin(pi*x)*cos(pi*y)\", \"0\", \"0\"]\n";
  else
    t += "exact = [\"sin(pi*x)*sin(pi*y)*sin(pi*z)\", \"0\", \"0\"]\n"
         "gradient = [\"pi*cos(pi*x)*sin(pi*y)*sin(pi*z)\", \"pi*sin(pi*x)*cos(pi*y)*sin(pi*z)\", "
         "\"pi*sin(pi*x)*sin(pi*y)*cos(pi*z)\", \"0\", \"0\", \"0\", \"0\", \"0\", \"0\"]\n";
  return write_parameters("glued_manufactured_" + std::to_string(dim) + "d_" + basis + ".toml", t);
}

void expect_optimal_orders(int dim, const std::string& basis) {
  SCOPED_TRACE(std::to_string(dim) + "D " + basis);
  const std::string file = glued_manufactured_file(dim, basis);
  std::vector<double> l2, en;
  const int first = dim == 2 ? 1 : 0;
  for (int level = first; level < first + 4; ++level) {
    Json r = run_file(file, {"mesh.levels=" + std::to_string(level)});
    const Json& l = r.at("levels").at(0);
    l2.push_back(r.at("result").at("verification").at("l2_error").number());
    en.push_back(r.at("result").at("verification").at("energy_error").number());
    std::printf(
        "glued manufactured %dD %s: level %d, %g dofs, L2 %.4e, energy %.4e, %g iterations, "
        "%g solver nonzeros, mortar %.3f s\n",
        dim, basis.c_str(), level, l.at("dofs").number(), l2.back(), en.back(), l.at("iterations").number(),
        l.at("solver_nonzeros").number(), l.at("time_mortar").number());
  }
  for (std::size_t k = 1; k < l2.size(); ++k) {
    const double r2 = std::log2(l2[k - 1] / l2[k]), r1 = std::log2(en[k - 1] / en[k]);
    std::printf("glued manufactured %dD %s: orders L2 %.3f, energy %.3f\n", dim, basis.c_str(), r2, r1);
    if (k == l2.size() - 1) {
      EXPECT_NEAR(r2, 2.0, 0.15);
      EXPECT_NEAR(r1, 1.0, 0.15);
    }
  }
}

}  // namespace

TEST(MortarConvergence, GluedNonMatchingOrders) { expect_optimal_orders(2, "dual"); }
TEST(MortarConvergence, GluedNonMatchingOrdersStandardBasis) { expect_optimal_orders(2, "standard"); }
TEST(MortarConvergence, GluedNonMatchingOrders3D) { expect_optimal_orders(3, "dual"); }
TEST(MortarConvergence, GluedNonMatchingOrders3DStandardBasis) { expect_optimal_orders(3, "standard"); }

namespace {

/// The InputError of a [[contact.pair]] with these surfaces on one of the
/// meshes in data/bad/.
std::string bad_pair_error(int dim, const std::string& slave, const std::string& master) {
  const std::string mesh = kData + "/bad/contact_surfaces_" + std::to_string(dim) + "d.geo";
  std::string t = "[problem]\ntype = \"signorini\"\n[mesh]\nfile = \"" + mesh +
                  "\"\nlevels = 0\n"
                  "[materials.default]\nyoung = 1.0\npoisson = 0.3\n"
                  "[[boundary]]\nname = \"" +
                  std::string(dim == 3 ? "top" : "lower_bottom") + "\"\ntype = \"dirichlet\"\nx = 0.0\ny = 0.0\n" +
                  (dim == 3 ? "z = 0.0\n" : "") + "[[contact.pair]]\nslave = \"" + slave + "\"\nmaster = \"" + master +
                  "\"\n"
                  "[solver]\ntype = \"tnnmg\"\n";
  const std::string file = write_parameters("bad_pair_" + slave + ".toml", t);
  const std::string message = test::input_error_of(file, {});
  std::printf("%dD slave '%s', master '%s': %s\n", dim, slave.c_str(), master.c_str(), message.c_str());
  EXPECT_NE(message.find(fs::path(file).filename().string()), std::string::npos) << message;
  EXPECT_NE(message.find("[contact.pair"), std::string::npos) << message;
  return message;
}

void expect_has(const std::string& message, const std::string& part) {
  EXPECT_NE(message.find(part), std::string::npos) << "'" << part << "' not in: " << message;
}

}  // namespace

TEST(MortarBadInput, SurfaceOfTheWrongDimensionIsNamed) {
  expect_has(bad_pair_error(3, "block", "edge_box_bottom"),
             "'block' is a volume, a contact surface must be a boundary surface");
  expect_has(bad_pair_error(3, "top_edge", "edge_box_bottom"), "'top_edge' is a curve");
  expect_has(bad_pair_error(3, "edge_box_bottom", "corner"), "'corner' is a point group");
  expect_has(bad_pair_error(2, "tip", "upper_top"),
             "'tip' is a point group, a contact surface must be a boundary curve");
  expect_has(bad_pair_error(2, "upper", "lower_bottom"), "'upper' is a surface (a 2D body)");
}

TEST(MortarBadInput, InteriorFacetsAreRejected) {
  for (int dim : {2, 3}) {
    const std::string name = dim == 3 ? "glued_face" : "glued_edge";
    const std::string m = bad_pair_error(dim, name, dim == 3 ? "edge_box_bottom" : "upper_top");
    expect_has(m, "[" + name + "]");
    expect_has(m, "bounds 2 cells: it is inside the mesh");
    expect_has(m, "facet with nodes");
  }
}

TEST(MortarBadInput, FoldedSurfaceIsRejected) {
  for (int dim : {2, 3}) {
    const std::string m = bad_pair_error(dim, "fold", dim == 3 ? "edge_box_bottom" : "lower_bottom");
    expect_has(m, "[fold]");
    expect_has(m, "with opposite orientations");
    expect_has(m, dim == 3 ? "meet at edge" : "meet at node");
  }
}

// Rigid modes are checked body by body: a body glued to a clamped one is
// held; a body touching another only by (frictionless) contact is not.
TEST(MortarBadInput, RigidModesPerBodyWithGlue) {
  const std::string glued = write_parameters("held_by_glue.toml", R"(
[problem]
type = "signorini"
[mesh]
file = ")" + kData + R"(/glued_blocks_3d.geo"
levels = 0
parameters = { N = 2, M = 3, recombine = 1 }
[materials.default]
young = 1.0
poisson = 0.3
[[boundary]]
name = "bottom"
type = "dirichlet"
x = 0.0
y = 0.0
z = 0.0
[[boundary]]
name = "top"
type = "neumann"
traction = [1e-3, -1e-3, 0.0]
[[contact.pair]]
slave = "upper_interface"
master = "lower_interface"
type = "glued"
[solver]
type = "tnnmg"
tolerance = 1e-10
)");
  Json r = run_file(glued, {});
  EXPECT_TRUE(r.at("converged").boolean());
  // The same without the glue: the upper block floats, and is named.
  std::ifstream in(glued);
  std::string text((std::istreambuf_iterator<char>(in)), {});
  text.replace(text.find("type = \"glued\""), 14, "type = \"contact\"");
  const std::string m = test::input_error_of(write_parameters("held_by_contact.toml", text), {});
  EXPECT_NE(m.find("body 'upper' is floating"), std::string::npos) << m;
  EXPECT_NE(m.find("held_by_contact.toml"), std::string::npos) << m;
}

// A rigid obstacle beside a mortar pair: a rigid disc pressed 0.01 into the
// side of the lower (master) cylinder. TNNMG and the active-set method
// agree, and the obstacle does work (the energy grows).
TEST(TwoBodyHertz, RigidObstacleBesideAMortarPair) {
  const std::string file = variant_of_two_cylinders("[[contact.pair]]", R"([obstacle]
type = "sphere"
centre = [1.12583, -0.35, 0.0]
radius = 0.31
allow_initial_penetration = true

[contact]
boundaries = ["lower_contact"]
search_distance = 0.1

[[contact.pair]])",
                                                    "with_obstacle.toml");
  const Json t = run_file(file, {"mesh.levels=2"});
  const Json p = run_file(file, {"mesh.levels=2", "solver.type=pdas-cholmod"});
  const Json free = run_file(kData + "/hertz_two_cylinders.toml", {"mesh.levels=2"});
  const double et = t.at("result").at("energy").number(), ep = p.at("result").at("energy").number();
  const double ef = free.at("result").at("energy").number();
  std::printf("two cylinders with a rigid disc: energy %.12e (tnnmg) %.12e (pdas-cholmod), without %.12e\n", et, ep,
              ef);
  EXPECT_NEAR(et, ep, 1e-9 * std::fabs(ep));
  EXPECT_GT(et, 1.2 * ef);
}
