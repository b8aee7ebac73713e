// Two bodies on non-matching meshes through `contactmg run` (mortar issue):
// the patch tests, tied and in contact, in 2D (line2 faces of tri3 / quad4) and 3D (tri3 / quad4 faces of tet4 / hex8)
// with mesh size ratios 10/3 and 3/10: a linear displacement field (constant
// stress) prescribed on the outer boundary is reproduced across the
// interface to round-off; and two-body Hertz.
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

/// A patch test parameter file: the field u = (a x, b y, c z) (+ shear
/// terms when glued) on every outer boundary, the interface glued or in
/// contact (then b < 0: compression across it, no shear).
std::string patch_file(int dim, bool glued, int recombine, int levels, int n_lower, int n_upper,
                       const std::string& basis = "dual") {
  const std::vector<std::string> field =
      glued ? std::vector<std::string>{"0.001*x + 0.0005*y - 0.0002*z", "-0.0003*x + 0.002*y + 0.0004*z",
                                       "0.0001*x - 0.0006*y + 0.0015*z"}
            : std::vector<std::string>{"0.0006*x", "-0.002*y", "0.0004*z"};
  std::vector<std::string> outer = {"left", "right", "bottom", "top"};
  if (dim == 3) {
    outer.push_back("front");
    outer.push_back("back");
  }
  std::string t = "[problem]\ntype = \"signorini\"\n[mesh]\nfile = \"" + kData + "/glued_blocks_" +
                  std::to_string(dim) + "d.geo\"\nlevels = " + std::to_string(levels) +
                  "\nparameters = { recombine = " + std::to_string(recombine) +
                  ", N = " + std::to_string(n_lower) + ", M = " + std::to_string(n_upper) + " }\n[materials.default]\nyoung = 1.0\npoisson = 0.3\n";
  const char* comp[3] = {"x", "y", "z"};
  for (const auto& b : outer) {
    t += "[[boundary]]\nname = \"" + b + "\"\ntype = \"dirichlet\"\n";
    for (int k = 0; k < dim; ++k) t += std::string(comp[k]) + " = \"" + field[k] + "\"\n";
  }
  t += "[[contact.pair]]\nslave = \"upper_interface\"\nmaster = \"lower_interface\"\ntype = \"";
  t += glued ? "glued" : "contact";
  t += "\"\ncrosspoints = \"remove\"\nbasis = \"" + basis + "\"\n[solver]\ntype = \"tnnmg\"\ntolerance = 1e-13\nmax_iterations = 100\n";
  t += "[verification]\nexact = [";
  for (int k = 0; k < dim; ++k) t += (k ? ", \"" : "\"") + field[k] + "\"";
  t += "]\n";
  return write_parameters("patch_" + std::to_string(dim) + (glued ? "g" : "c") + std::to_string(recombine) + "_" +
                              std::to_string(n_lower) + "_" + std::to_string(n_upper) + basis + "_l" +
                              std::to_string(levels) + ".toml",
                          t);
}

/// Slave: the upper body, n_upper divisions per unit length; master: the
/// lower one, n_lower.
void expect_patch(int dim, bool glued, int recombine, int levels, int n_lower, int n_upper,
                  const std::string& basis = "dual") {
  const std::string what = std::to_string(dim) + "D " + (glued ? "glued" : "contact") +
                           (recombine ? " quad/hex" : " simplex") + " master:slave " + std::to_string(n_lower) +
                           ":" + std::to_string(n_upper) + " " + basis + " basis, level " + std::to_string(levels);
  SCOPED_TRACE(what);
  Json r = run_file(patch_file(dim, glued, recombine, levels, n_lower, n_upper, basis), {});
  const Json& v = r.at("result").at("verification");
  std::printf("patch test %s: nodal error %.2e, stress spread %.2e\n", what.c_str(),
              v.at("relative_nodal_error").number(), v.at("relative_stress_spread").number());
  EXPECT_LE(v.at("relative_nodal_error").number(), 1e-10);
  EXPECT_LE(v.at("relative_stress_spread").number(), 1e-10);
  if (!glued) {
    EXPECT_GT(r.at("result").at("contact").at("active_nodes").number(), 0);
  }
}

// Mesh size ratio 10/3 with the fine side as slave, and 3/10 (a coarse
// slave against a fine master); 2D meshes on level 1 (ratio kept).
void expect_patch_both_ways(int dim, bool glued, int recombine, int levels, const std::string& basis = "dual") {
  expect_patch(dim, glued, recombine, levels, 3, 10, basis);
  expect_patch(dim, glued, recombine, levels, 10, 3, basis);
}

}  // namespace

TEST(MortarPatch, Glued2DTriangles) { expect_patch_both_ways(2, true, 0, 1); }
TEST(MortarPatch, Glued2DQuads) { expect_patch_both_ways(2, true, 1, 1); }
TEST(MortarPatch, Contact2DTriangles) { expect_patch_both_ways(2, false, 0, 1); }
TEST(MortarPatch, Contact2DQuads) { expect_patch_both_ways(2, false, 1, 1); }
TEST(MortarPatch, Glued3DHexahedra) { expect_patch_both_ways(3, true, 1, 0); }
TEST(MortarPatch, Contact3DHexahedra) { expect_patch_both_ways(3, false, 1, 0); }
// tri3 faces: held to 1e-5 only while CGAL's inexact-constructions triangle
// intersection lost area where slave and master edges lie on one grid line
// (transfer/polygon_clipping.hh); the faces with only rim nodes of the
// crosspoint modification are now given to the neighbouring multipliers.
TEST(MortarPatch, Glued3DTetrahedra) { expect_patch_both_ways(3, true, 0, 0); }
TEST(MortarPatch, Contact3DTetrahedra) { expect_patch_both_ways(3, false, 0, 0); }
// The standard (Lagrange) multiplier basis, tied interfaces only.
TEST(MortarPatch, Glued2DTrianglesStandardBasis) { expect_patch_both_ways(2, true, 0, 1, "standard"); }
TEST(MortarPatch, Glued2DQuadsStandardBasis) { expect_patch_both_ways(2, true, 1, 1, "standard"); }
TEST(MortarPatch, Glued3DHexahedraStandardBasis) { expect_patch_both_ways(3, true, 1, 0, "standard"); }
TEST(MortarPatch, Glued3DTetrahedraStandardBasis) { expect_patch_both_ways(3, true, 0, 0, "standard"); }
// Level 2 with 3 and 7 divisions (12 and 28): grid lines of the two sides
// coincide every 1/4 and on the whole rim; collinear edges made CGAL's
// inexact triangle intersection count some slave faces up to 1.9 times
// (nodal error 8.2e-5; polygon_clipping.hh).
TEST(MortarPatch, Glued3DHexahedraFinerLevel) { expect_patch(3, true, 1, 2, 3, 7); }

namespace {

// The issue's rate study: every level's TNNMG rate ≤ 0.4, growing by at
// most 0.1 per level over the three finest.
void expect_rates_level_independent(const Json& r, const char* what) {
  const Json& levels = r.at("levels");
  std::vector<double> rates;
  for (std::size_t i = 0; i < levels.size(); ++i) {
    const Json& l = levels.at(i);
    rates.push_back(l.at("rate").number());
    std::printf("%s: level %g, %g dofs, %g iterations, rate %.3f\n", what, l.at("level").number(),
                l.at("dofs").number(), l.at("iterations").number(), rates.back());
    EXPECT_LE(rates.back(), 0.4);
    EXPECT_EQ(l.at("energy_increases").number(), 0);
  }
  ASSERT_GE(rates.size(), 3u);
  for (std::size_t k = rates.size() - 2; k < rates.size(); ++k) EXPECT_LE(rates[k] - rates[k - 1], 0.1);
}

}  // namespace

TEST(TwoBodyHertz, CylindersPressureRadiusAndRates) {
  Json r = run_file(kData + "/hertz_two_cylinders.toml", {"mesh.levels=5", "solver.levels=all", "solver.first_level=0"});
  expect_rates_level_independent(r, "two cylinders");
  const Json& c = r.at("result").at("contact");
  const double F = c.at("total_force").at(1).number();
  const double Estar = 1.0 / (2 * (1 - 0.3 * 0.3)), R = 0.5;
  const double a = std::sqrt(4 * F * R / (M_PI * Estar)), p0 = 2 * F / (M_PI * a);
  std::printf("two cylinders: F %.6g, a %.4g (measured %.4g), p0 %.5g (measured %.5g)\n", F, a,
              c.at("contact_radius").number(), p0, c.at("max_pressure").number());
  EXPECT_NEAR(c.at("max_pressure").number(), p0, 0.03 * p0);
  EXPECT_NEAR(c.at("contact_radius").number(), a, 2.5 * 0.03 / 32);  // one (master) mesh size near contact
}

TEST(TwoBodyHertz, SphereOnBlockPressure) {
  // Levels 0-2 here (level 3, 1,051,170 dofs, is the bench's size: p_max/p0
  // 1.033, |r - a| = 0.0002, rate 0.042).
  Json r = run_file(kData + "/hertz_sphere_on_block.toml", {"mesh.levels=2", "solver.levels=all", "solver.first_level=0"});
  expect_rates_level_independent(r, "sphere on block");
  const Json& c = r.at("result").at("contact");
  const double F = c.at("total_force").at(2).number();
  const double Estar = 1.0 / (2 * (1 - 0.3 * 0.3)), R = 1.0;
  const double a = std::cbrt(3 * F * R / (4 * Estar)), p0 = 3 * F / (2 * M_PI * a * a);
  std::printf("sphere on block: F %.6g, a %.4g (measured %.4g), p0 %.5g (measured %.5g), rate %.3f\n", F, a,
              c.at("contact_radius").number(), p0, c.at("max_pressure").number(),
              r.at("levels").at(r.at("levels").size() - 1).at("rate").number());
  EXPECT_NEAR(c.at("max_pressure").number(), p0, 0.05 * p0);
  // Measured (level 2): p_max/p0 1.045, |r - a| = 0.0007 = 0.05 hc/4 (rates
  // 0.092, 0.022, 0.032). It was 0.0165 while the sphere's seam curve was
  // left out of the grading (edges ~0.17 at the pole on level 0, see the
  // .geo); a quarter of the level's slave mesh size hc/4 is allowed.
  EXPECT_NEAR(c.at("contact_radius").number(), a, 0.25 * 0.06 / 4);
}

namespace {

/// Sphere on block at mesh.parameters.ratio = 2, level 2, with the given
/// slave and master (a copy of the shipped file with the pair swapped).
Json sphere_on_block(bool swapped) {
  std::ifstream in(kData + "/hertz_sphere_on_block.toml");
  std::string text((std::istreambuf_iterator<char>(in)), {});
  auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) text.replace(at, from.size(), to);
  };
  replace("file = \"hertz_sphere_on_block.geo\"", "file = \"" + kData + "/hertz_sphere_on_block.geo\"");
  if (swapped) {
    replace("slave = \"sphere_contact\"", "slave = \"block_top\"");
    replace("master = \"block_top\"", "master = \"sphere_contact\"");
  }
  return run_file(write_parameters(swapped ? "sphere_on_block_swapped.toml" : "sphere_on_block.toml", text),
                  {"mesh.levels=2", "mesh.parameters.ratio=2"});
}

}  // namespace

// Either side may be the slave: the curved master above a flat slave used to
// take 106 TNNMG iterations (level 1), 47 (level 2), because slave nodes
// beyond the search distance, covered by slivers of master faces where the
// search stopped, got multipliers with Σ|M_pk|/D_pp up to 17 (now 18 and 18
// iterations; 9 and 8 since the sphere is graded at its pole, see the .geo).
// The force is the one on the slave body, so it changes sign.
// Measured (level 2): F = 2.509e-3 / -2.540e-3, radius 0.139 / 0.167 for
// a = 0.151 / 0.151; p_max / p0 = 1.29 / 1.06 -- the block is not graded at
// ratio 2 (edges ~0.25 near the contact, see the .geo) and nodal peak values
// scatter, so radius and p_max are only checked loosely.
TEST(TwoBodyHertz, SphereOnBlockEitherSideIsSlave) {
  const Json a = sphere_on_block(false), b = sphere_on_block(true);
  const Json& ca = a.at("result").at("contact");
  const Json& cb = b.at("result").at("contact");
  const double Fa = ca.at("total_force").at(2).number(), Fb = cb.at("total_force").at(2).number();
  const double Estar = 1.0 / (2 * (1 - 0.3 * 0.3));
  std::printf("sphere on block, ratio 2: F %.6g / %.6g, p_max %.5g / %.5g, radius %.4g / %.4g, iterations %g / %g\n",
              Fa, Fb, ca.at("max_pressure").number(), cb.at("max_pressure").number(),
              ca.at("contact_radius").number(), cb.at("contact_radius").number(),
              a.at("levels").at(0).at("iterations").number(), b.at("levels").at(0).at("iterations").number());
  EXPECT_GT(Fa, 0);
  EXPECT_NEAR(-Fb, Fa, 0.03 * Fa);
  for (const Json* r : {&a, &b}) {
    const Json& c = r->at("result").at("contact");
    const double F = std::fabs(c.at("total_force").at(2).number());
    const double radius = std::cbrt(3 * F / (4 * Estar)), p0 = 3 * F / (2 * M_PI * radius * radius);
    EXPECT_LE(r->at("levels").at(0).at("iterations").number(), 30);
    EXPECT_NEAR(c.at("contact_radius").number(), radius, 0.03);  // half the block's mesh size (~0.06)
    EXPECT_NEAR(c.at("max_pressure").number(), p0, 0.4 * p0);
  }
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
  const std::string message = test::input_error_of(
      variant_of_two_cylinders("type = \"contact\"", "type = \"contact\"\nbasis = \"standard\"", "standard_contact.toml"),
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

TEST(MortarBadInput, SurfacesThatNeverMeetAreSolvedWithoutThePair) {
  Json r = run_file(variant_of_two_cylinders("master = \"lower_contact\"", "master = \"lower_bottom\"", "apart.toml"),
                    {"mesh.levels=1"});
  EXPECT_EQ(r.at("result").at("contact").at("active_nodes").number(), 0);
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
       "crosspoints = \"remove\"\nbasis = \"" + basis + "\"\n[solver]\ntype = \"tnnmg\"\ntolerance = " +
       (dim == 2 ? "1e-12" : "1e-10") + "\nmax_iterations = 300\n[verification]\n";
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
    std::printf("glued manufactured %dD %s: level %d, %g dofs, L2 %.4e, energy %.4e, %g iterations, "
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

// The mortar basis change on every level (transfer/basis_change.hh, "Coarse
// levels") keeps the V-cycle rate level independent on glued interfaces.
// Measured 0.276, 0.335, 0.344 on levels 2, 4, 6 (iterations 21, 24, 24);
// with the change on the finest level only it was 0.28, 0.45, 0.65 (21, 32,
// 55 iterations), the W-cycle 0.24, 0.25, 0.25.
TEST(MortarConvergence, GluedVCycleRateIsLevelIndependent) {
  const std::string file = glued_manufactured_file(2, "dual");
  std::vector<double> rate;
  for (int level : {2, 4, 6}) {
    Json r = run_file(file, {"mesh.levels=" + std::to_string(level), "output.write=false"});
    const Json& l = r.at("levels").at(0);
    EXPECT_TRUE(r.at("converged").boolean());
    rate.push_back(l.at("rate").number());
    std::printf("glued manufactured 2D dual, V-cycle: level %d, %g iterations, rate %.3f\n", level,
                l.at("iterations").number(), rate.back());
  }
  EXPECT_LE(rate[2], 0.38);
  EXPECT_LE((rate[2] - rate[0]) / 4, 0.03);  // per level, levels 2 to 6
  EXPECT_LE(rate[2] - rate[1], 0.03);        // levels 4 to 6
}

namespace {

/// The InputError of a [[contact.pair]] with these surfaces on one of the
/// meshes in data/bad/.
std::string bad_pair_error(int dim, const std::string& slave, const std::string& master) {
  const std::string mesh = kData + "/bad/contact_surfaces_" + std::to_string(dim) + "d.geo";
  std::string t = "[problem]\ntype = \"signorini\"\n[mesh]\nfile = \"" + mesh + "\"\nlevels = 0\n"
                  "[materials.default]\nyoung = 1.0\npoisson = 0.3\n"
                  "[[boundary]]\nname = \"" + std::string(dim == 3 ? "top" : "lower_bottom") +
                  "\"\ntype = \"dirichlet\"\nx = 0.0\ny = 0.0\n" + (dim == 3 ? "z = 0.0\n" : "") +
                  "[[contact.pair]]\nslave = \"" + slave + "\"\nmaster = \"" + master + "\"\n"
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
  expect_has(bad_pair_error(2, "tip", "upper_top"), "'tip' is a point group, a contact surface must be a boundary curve");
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

[[contact.pair]])", "with_obstacle.toml");
  const Json t = run_file(file, {"mesh.levels=2"});
  const Json p = run_file(file, {"mesh.levels=2", "solver.type=pdas-cholmod"});
  const Json free = run_file(kData + "/hertz_two_cylinders.toml", {"mesh.levels=2"});
  const double et = t.at("result").at("energy").number(), ep = p.at("result").at("energy").number();
  const double ef = free.at("result").at("energy").number();
  std::printf("two cylinders with a rigid disc: energy %.12e (tnnmg) %.12e (pdas-cholmod), without %.12e\n", et, ep, ef);
  EXPECT_NEAR(et, ep, 1e-9 * std::fabs(ep));
  EXPECT_GT(et, 1.2 * ef);
}
