// Two bodies on non-matching meshes through the library: contact::ContactProblem with its mortar pairs, the mesh
// from data/*.geo (grid::load_mesh with the parameters the parameter files set), materials, boundary conditions
// and pairs written in C++, no parameter file and no `contactmg run`.
//
// Asserted (the assertions and tolerances the parameter-file versions had in test_apps_mortar.cc):
//  - the mortar patch tests, glued and in contact, 2D (line2 faces of tri3 / quad4) and 3D (tri3 / quad4 faces of
//    tet4 / hex8), mesh size ratios 10/3 and 3/10 (the finer or the coarser side as slave), the dual and (glued)
//    the standard multiplier basis, and hexahedra on level 2: the linear field prescribed on the outer boundary is
//    reproduced across the interface (relative nodal error and cell stress spread ≤ 1e-10), contact is active;
//  - two-body Hertz, two cylinders (levels 0-5) and a hemisphere on a block (levels 0-2): p_max within 3 % / 5 %
//    of p0, the contact radius within a fraction of the mesh size of a, TNNMG rates ≤ 0.4 on every level growing
//    by at most 0.1 per level, no energy increase; either side of the hemisphere / block pair may be the slave;
//  - the glued V-cycle rate study: the rate stays level independent on levels 2, 4, 6 (basis change on every level).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>
#include <vector>

#include "contact/assembly.hh"
#include "contact/contact_problem.hh"
#include "contact/error_norms.hh"
#include "contact/postprocess.hh"
#include "grid/gmsh_reader.hh"
#include "grid/grid_hierarchy.hh"

namespace cmg::contact {
namespace {

const std::string kData = CONTACTMG_DATA_DIR;
using transfer::MultiplierBasis;

/// data/<file> meshed by gmsh (its DefineConstant[]s overridden by `parameters`), refined `levels` times with the
/// new boundary nodes moved onto the CAD surfaces (as `contactmg run` does).
grid::GridHierarchy load_hierarchy(const std::string& file, int levels, std::map<std::string, double> parameters = {}) {
  grid::MeshReadOptions options;
  options.parameters = std::move(parameters);
  grid::LoadedMesh loaded = grid::load_mesh(kData + "/" + file, options);
  return grid::GridHierarchy(std::move(loaded.mesh), levels, loaded.projector.get());
}

/// E = 1, ν = 0.3 in every body ([materials.default] of the parameter files).
std::map<int, LinearElasticMaterial> unit_materials(const grid::Mesh& mesh) {
  std::map<int, LinearElasticMaterial> m;
  for (int id : mesh.cell_material) m[id] = {1.0, 0.3};
  return m;
}

BoundaryCondition dirichlet(const std::string& boundary, const std::vector<Expression>& value) {
  BoundaryCondition bc{boundary, BoundaryCondition::Kind::dirichlet, {}};
  for (std::size_t k = 0; k < value.size(); ++k) bc.value[k] = value[k];
  return bc;
}

/// A two-body problem but its mesh: data, pairs, solver and stop criterion.
struct TwoBodySetup {
  std::vector<BoundaryCondition> conditions;
  VectorExpression body_force;
  std::vector<PairOptions> pairs;
  solver::BoxSolverOptions tnnmg;
  ContactSolveOptions stop;
};

/// One level (levels 0..level carry the multigrid hierarchy) solved by TNNMG from zero.
Solution solve_level(const grid::GridHierarchy& h, int level, const TwoBodySetup& setup) {
  const grid::Mesh& mesh = h.level(level);
  ContactProblem p(h, level, assemble_elasticity(mesh, unit_materials(mesh), setup.body_force, setup.conditions));
  for (const PairOptions& pair : setup.pairs) p.add_pair(pair);
  return p.solve("tnnmg", setup.tnnmg, setup.stop);
}

// ---- Patch tests -------------------------------------------------------------------------------------------------

/// The patch test's two figures through the library (contact/error_norms.hh).
double relative_nodal_error(const grid::Mesh& mesh, const solver::Vector& u, const VectorExpression& exact) {
  return nodal_error(
             mesh, u, mesh.dim, [&](const grid::Point& p) { return exact(p[0], p[1], p[2]); }, mesh.dim)
      .relative();
}

double relative_stress_spread(const grid::Mesh& mesh, const solver::Vector& u) {
  return contact::relative_stress_spread(mesh, unit_materials(mesh), u);
}

/// The glued blocks of data/glued_blocks_<dim>d.geo (lower: n_lower divisions per unit length, the master; upper:
/// n_upper, the slave) with u = (a x, b y, c z) (+ shear terms when glued) on every outer boundary, the interface
/// y = 1/2 glued or in contact (then b < 0: compression across it, no shear).
void expect_patch(int dim, bool glued, int recombine, int levels, int n_lower, int n_upper,
                  MultiplierBasis basis = MultiplierBasis::dual) {
  const std::string what = std::to_string(dim) + "D " + (glued ? "glued" : "contact") +
                           (recombine ? " quad/hex" : " simplex") + " master:slave " + std::to_string(n_lower) + ":" +
                           std::to_string(n_upper) + (basis == MultiplierBasis::dual ? " dual" : " standard") +
                           " basis, level " + std::to_string(levels);
  SCOPED_TRACE(what);
  const std::vector<std::string> field =
      glued ? std::vector<std::string>{"0.001*x + 0.0005*y - 0.0002*z", "-0.0003*x + 0.002*y + 0.0004*z",
                                       "0.0001*x - 0.0006*y + 0.0015*z"}
            : std::vector<std::string>{"0.0006*x", "-0.002*y", "0.0004*z"};
  const VectorExpression exact(std::vector<std::string>(field.begin(), field.begin() + dim));
  const grid::GridHierarchy h = load_hierarchy("glued_blocks_" + std::to_string(dim) + "d.geo", levels,
                                               {{"recombine", recombine}, {"N", n_lower}, {"M", n_upper}});
  TwoBodySetup setup;
  std::vector<std::string> outer = {"left", "right", "bottom", "top"};
  if (dim == 3) outer.insert(outer.end(), {"front", "back"});
  for (const std::string& b : outer) {
    std::vector<Expression> value;
    for (int k = 0; k < dim; ++k) value.push_back(exact[k]);
    setup.conditions.push_back(dirichlet(b, value));
  }
  PairOptions pair{"upper_interface", "lower_interface", glued, {}};
  pair.mortar.basis = basis;
  pair.mortar.boundary = transfer::SurfaceBoundary::remove;
  setup.pairs = {pair};
  setup.stop.tolerance = 1e-13;
  setup.stop.max_iterations = 100;

  const Solution s = solve_level(h, levels, setup);
  const double nodal = relative_nodal_error(h.finest(), s.u, exact), spread = relative_stress_spread(h.finest(), s.u);
  std::printf("patch test %s: nodal error %.2e, stress spread %.2e, %d iterations\n", what.c_str(), nodal, spread,
              s.result.iterations);
  EXPECT_TRUE(s.result.converged) << s.result.reason;
  EXPECT_LE(nodal, 1e-10);
  EXPECT_LE(spread, 1e-10);
  if (!glued) {
    ASSERT_TRUE(s.contact.has_value());
    EXPECT_GT(s.contact->n_active, 0);
  }
}

// Mesh size ratio 10/3 with the fine side as slave, and 3/10 (a coarse slave against a fine master); 2D meshes on
// level 1 (ratio kept).
void expect_patch_both_ways(int dim, bool glued, int recombine, int levels,
                            MultiplierBasis basis = MultiplierBasis::dual) {
  expect_patch(dim, glued, recombine, levels, 3, 10, basis);
  expect_patch(dim, glued, recombine, levels, 10, 3, basis);
}

TEST(MortarPatch, Glued2DTriangles) { expect_patch_both_ways(2, true, 0, 1); }
TEST(MortarPatch, Glued2DQuads) { expect_patch_both_ways(2, true, 1, 1); }
TEST(MortarPatch, Contact2DTriangles) { expect_patch_both_ways(2, false, 0, 1); }
TEST(MortarPatch, Contact2DQuads) { expect_patch_both_ways(2, false, 1, 1); }
TEST(MortarPatch, Glued3DHexahedra) { expect_patch_both_ways(3, true, 1, 0); }
TEST(MortarPatch, Contact3DHexahedra) { expect_patch_both_ways(3, false, 1, 0); }
// tri3 faces: held to 1e-5 only while CGAL's inexact-constructions triangle intersection lost area where slave and
// master edges lie on one grid line (transfer/polygon_clipping.hh); the faces with only rim nodes of the
// crosspoint modification are now given to the neighbouring multipliers.
TEST(MortarPatch, Glued3DTetrahedra) { expect_patch_both_ways(3, true, 0, 0); }
TEST(MortarPatch, Contact3DTetrahedra) { expect_patch_both_ways(3, false, 0, 0); }
// The standard (Lagrange) multiplier basis, tied interfaces only.
TEST(MortarPatch, Glued2DTrianglesStandardBasis) { expect_patch_both_ways(2, true, 0, 1, MultiplierBasis::standard); }
TEST(MortarPatch, Glued2DQuadsStandardBasis) { expect_patch_both_ways(2, true, 1, 1, MultiplierBasis::standard); }
TEST(MortarPatch, Glued3DHexahedraStandardBasis) { expect_patch_both_ways(3, true, 1, 0, MultiplierBasis::standard); }
TEST(MortarPatch, Glued3DTetrahedraStandardBasis) { expect_patch_both_ways(3, true, 0, 0, MultiplierBasis::standard); }
// Level 2 with 3 and 7 divisions (12 and 28): grid lines of the two sides coincide every 1/4 and on the whole rim;
// collinear edges made CGAL's inexact triangle intersection count some slave faces up to 1.9 times (nodal error
// 8.2e-5; polygon_clipping.hh).
TEST(MortarPatch, Glued3DHexahedraFinerLevel) { expect_patch(3, true, 1, 2, 3, 7); }

// ---- Pairs that cannot work --------------------------------------------------------------------------------------

/// Two unit-wide blocks meshed independently (built-in kernel, h = 0.125 below, 0.1 above): the lower one
/// [0,1]x[0,0.5] clamped at its bottom, the upper one starting at y = 0.5 − overlap + gap, its top pushed down by
/// 0.01; the pair: upper_interface (slave) / lower_interface. `tilt` raises the upper block's right end by that much.
grid::GridHierarchy two_blocks(double overlap, double gap, double tilt = 0.0) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("contactmg_pairs_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string geo = (dir / "blocks.geo").string();
  std::ofstream(geo) << "Point(1) = {0, 0, 0, 0.125}; Point(2) = {1, 0, 0, 0.125};\n"
                        "Point(3) = {1, 0.5, 0, 0.125}; Point(4) = {0, 0.5, 0, 0.125};\n"
                        "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
                        "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
                     << "y0 = " << 0.5 - overlap + gap << ";\n"
                     << "t = " << tilt << ";\n"
                     << "Point(5) = {0, y0, 0, 0.1}; Point(6) = {1, y0 + t, 0, 0.1};\n"
                        "Point(7) = {1, y0 + 0.5, 0, 0.1}; Point(8) = {0, y0 + 0.5, 0, 0.1};\n"
                        "Line(5) = {5, 6}; Line(6) = {6, 7}; Line(7) = {7, 8}; Line(8) = {8, 5};\n"
                        "Curve Loop(2) = {5, 6, 7, 8}; Plane Surface(2) = {2};\n"
                        "Physical Curve(\"bottom\") = {1}; Physical Curve(\"lower_interface\") = {3};\n"
                        "Physical Curve(\"upper_interface\") = {5}; Physical Curve(\"top\") = {7};\n"
                        "Physical Surface(\"lower\") = {1}; Physical Surface(\"upper\") = {2};\n";
  grid::LoadedMesh loaded = grid::load_mesh(geo, {});
  std::filesystem::remove_all(dir);
  return grid::GridHierarchy(std::move(loaded.mesh), 1, loaded.projector.get());
}

TwoBodySetup two_blocks_setup(const std::string& slave = "upper_interface") {
  TwoBodySetup setup;
  setup.conditions = {dirichlet("top", {Expression(0.0), Expression(-0.01)}),
                      dirichlet("bottom", {Expression(0.0), Expression(0.0)})};
  PairOptions pair{slave, "lower_interface", false, {}};
  pair.mortar.search_distance = 0.05;
  setup.pairs = {pair};
  setup.stop.tolerance = 1e-10;
  setup.stop.max_iterations = 100;
  return setup;
}

/// The ProblemDataError message of solving the two blocks (empty if none).
std::string pair_error_of(const grid::GridHierarchy& h, const TwoBodySetup& setup) {
  try {
    solve_level(h, 1, setup);
  } catch (const ProblemDataError& e) {
    EXPECT_EQ(e.part(), ProblemPart::pair);
    return e.what();
  }
  return "";
}

// A pair that cannot work is an error, never a run without it (which would let the bodies pass through each other
// with exit 0): the same boundary on both sides, surfaces that never meet within the search distance, bodies placed
// into each other. A small initial overlap is an interference fit: a warning, and the constraint holds.
TEST(MortarPairs, PairsThatCannotWorkAreErrors) {
  const grid::GridHierarchy touching = two_blocks(0.0, 0.0);
  const std::string same = pair_error_of(touching, two_blocks_setup("lower_interface"));
  EXPECT_NE(same.find("are the same boundary"), std::string::npos) << same;

  const grid::GridHierarchy apart = two_blocks(0.0, 0.2);
  const std::string never = pair_error_of(apart, two_blocks_setup());
  EXPECT_NE(never.find("never come within the search distance 0.05"), std::string::npos) << never;
  EXPECT_NE(never.find("pair 0 (upper_interface / lower_interface)"), std::string::npos) << never;

  const grid::GridHierarchy inside = two_blocks(0.2, 0.0);
  TwoBodySetup deep = two_blocks_setup();
  deep.pairs[0].mortar.search_distance = 0.5;
  const std::string placed = pair_error_of(inside, deep);
  EXPECT_NE(placed.find("placed into each other"), std::string::npos) << placed;

  const grid::GridHierarchy fit = two_blocks(0.004, 0.0);
  const grid::Mesh& mesh = fit.level(1);
  const TwoBodySetup setup = two_blocks_setup();
  ContactProblem p(fit, 1, assemble_elasticity(mesh, unit_materials(mesh), {}, setup.conditions));
  p.add_pair(setup.pairs[0]);
  const Solution s = p.solve("tnnmg", setup.tnnmg, setup.stop);
  EXPECT_TRUE(s.result.converged) << s.result.reason;
  ASSERT_EQ(p.setup_info().warnings.size(), 1u);
  EXPECT_NE(p.setup_info().warnings[0].message.find("interference fit"), std::string::npos)
      << p.setup_info().warnings[0].message;
  ASSERT_TRUE(s.contact.has_value());
  EXPECT_GT(s.contact->n_active, 0);
  // The overlap went into the bounds: the slave nodes must move out by at least it (a positive lower bound on
  // their normal displacement), and the solution keeps them.
  const TransformedSystem& ts = p.system();
  EXPECT_NEAR(ts.pair_constraints()[0].max_penetration(), 0.004, 1e-6);
  EXPECT_GT(ts.lower().maxCoeff(), 0.003);
  const solver::Vector x = ts.to_solver(s.u);
  EXPECT_GE((x - ts.lower()).minCoeff(), -1e-10);
}

// A search distance shorter than the approach constrains only the slave nodes within it; the others must not
// pass through the master silently. The upper block's interface rises from gap 0 at x = 0 to 0.004 at x = 1 and
// its top is pushed down by 0.01: with search distance 0.001 only the nodes at x < 0.25 are constrained and the
// rest of the slave surface ends up inside the lower block — an error naming the pair and the deepest node; with
// 0.05 (every node constrained) the same problem solves.
TEST(MortarPairs, SlaveNodesBeyondTheSearchDistanceThatPenetrateAreAnError) {
  const grid::GridHierarchy tilted = two_blocks(0.0, 0.0, 0.004);
  TwoBodySetup short_search = two_blocks_setup();
  short_search.pairs[0].mortar.search_distance = 0.001;
  const std::string missed = pair_error_of(tilted, short_search);
  EXPECT_NE(missed.find("pair 0 (upper_interface / lower_interface)"), std::string::npos) << missed;
  EXPECT_NE(missed.find("have passed through the master surface"), std::string::npos) << missed;
  EXPECT_NE(missed.find("the search distance 0.001 is shorter than the approach"), std::string::npos) << missed;
  EXPECT_EQ(pair_error_of(tilted, two_blocks_setup()), "");
}

// ---- Two-body Hertz ----------------------------------------------------------------------------------------------

const double kEstar = 1.0 / (2 * (1 - 0.3 * 0.3));  // 1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2

/// The [solver] of data/hertz_*.toml: TNNMG with two CG steps preconditioned by V(3,3) per iteration, relative
/// correction 1e-10, at most 200 iterations.
TwoBodySetup hertz_setup(const std::string& pressed, const std::string& clamped, int dim, PairOptions pair) {
  TwoBodySetup setup;
  std::vector<Expression> down(dim, Expression(0.0)), zero(dim, Expression(0.0));
  down[dim - 1] = Expression(-0.02);  // delta
  setup.conditions = {dirichlet(pressed, down), dirichlet(clamped, zero)};
  setup.pairs = {std::move(pair)};
  solver::TnnmgOptions& t = setup.tnnmg.tnnmg;
  t.linear.pre_smoothing = t.linear.post_smoothing = 3;
  t.linear_correction = solver::TnnmgOptions::LinearCorrection::pcg;
  t.linear_cycles = 2;
  setup.stop.tolerance = 1e-10;
  setup.stop.max_iterations = 200;
  return setup;
}

/// Every level of the hierarchy, each solved from zero (solver.levels = "all", first_level = 0).
std::vector<Solution> solve_every_level(const grid::GridHierarchy& h, const TwoBodySetup& setup) {
  std::vector<Solution> out;
  for (int l = 0; l < h.n_levels(); ++l) out.push_back(solve_level(h, l, setup));
  return out;
}

// The rate study: every level's TNNMG rate ≤ 0.4, growing by at most 0.1 per level over the three finest.
void expect_rates_level_independent(const std::vector<Solution>& levels, const char* what) {
  std::vector<double> rates;
  for (const Solution& s : levels) {
    rates.push_back(s.result.rate);
    std::printf("%s: level %d, %ld dofs, %d iterations, rate %.3f\n", what, s.level, static_cast<long>(s.u.size()),
                s.result.iterations, rates.back());
    EXPECT_TRUE(s.result.converged) << s.result.reason;
    EXPECT_LE(rates.back(), 0.4);
    EXPECT_EQ(s.result.energy_increases, 0);
  }
  ASSERT_GE(rates.size(), 3u);
  for (std::size_t k = rates.size() - 2; k < rates.size(); ++k) EXPECT_LE(rates[k] - rates[k - 1], 0.1);
}

/// data/hertz_two_cylinders.toml: the upper half disc's top pressed down, the lower one's bottom clamped, the finer
/// upper contact curve the slave.
TwoBodySetup two_cylinders() {
  PairOptions pair{"upper_contact", "lower_contact", false, {}};
  pair.mortar.search_distance = 0.2;
  return hertz_setup("upper_top", "lower_bottom", 2, pair);
}

/// data/hertz_sphere_on_block.toml (or its pair swapped: the block's top the slave).
TwoBodySetup sphere_on_block(bool swapped = false) {
  PairOptions pair{"sphere_contact", "block_top", false, {}};
  if (swapped) std::swap(pair.slave, pair.master);
  pair.mortar.search_distance = 0.05;
  return hertz_setup("sphere_top", "block_bottom", 3, pair);
}

TEST(TwoBodyHertz, CylindersPressureRadiusAndRates) {
  const grid::GridHierarchy h = load_hierarchy("hertz_two_cylinders.geo", 5);
  const std::vector<Solution> levels = solve_every_level(h, two_cylinders());
  expect_rates_level_independent(levels, "two cylinders");
  const ContactSummary& c = levels.back().contact.value();
  const double F = c.total_force[1], R = 0.5;
  const double a = std::sqrt(4 * F * R / (M_PI * kEstar)), p0 = 2 * F / (M_PI * a);
  std::printf("two cylinders: F %.6g, a %.4g (measured %.4g), p0 %.5g (measured %.5g)\n", F, a, c.contact_radius, p0,
              c.max_pressure);
  EXPECT_NEAR(c.max_pressure, p0, 0.03 * p0);
  EXPECT_NEAR(c.contact_radius, a, 2.5 * 0.03 / 32);  // one (master) mesh size near contact
}

TEST(TwoBodyHertz, SphereOnBlockPressure) {
  // Levels 0-2 here (level 3, 1,051,170 dofs, is the bench's size: p_max/p0 1.033, |r - a| = 0.0002, rate 0.042).
  const grid::GridHierarchy h = load_hierarchy("hertz_sphere_on_block.geo", 2);
  const std::vector<Solution> levels = solve_every_level(h, sphere_on_block());
  expect_rates_level_independent(levels, "sphere on block");
  const ContactSummary& c = levels.back().contact.value();
  const double F = c.total_force[2], R = 1.0;
  const double a = std::cbrt(3 * F * R / (4 * kEstar)), p0 = 3 * F / (2 * M_PI * a * a);
  std::printf("sphere on block: F %.6g, a %.4g (measured %.4g), p0 %.5g (measured %.5g), rate %.3f\n", F, a,
              c.contact_radius, p0, c.max_pressure, levels.back().result.rate);
  EXPECT_NEAR(c.max_pressure, p0, 0.05 * p0);
  // Measured (level 2): p_max/p0 1.045, |r - a| = 0.0007 = 0.05 hc/4 (rates 0.092, 0.022, 0.032). It was 0.0165
  // while the sphere's seam curve was left out of the grading (edges ~0.17 at the pole on level 0, see the .geo);
  // a quarter of the level's slave mesh size hc/4 is allowed.
  EXPECT_NEAR(c.contact_radius, a, 0.25 * 0.06 / 4);
}

// Either side may be the slave: the curved master above a flat slave used to take 106 TNNMG iterations (level 1),
// 47 (level 2), because slave nodes beyond the search distance, covered by slivers of master faces where the search
// stopped, got multipliers with Σ|M_pk|/D_pp up to 17 (now 18 and 18 iterations; 9 and 8 since the sphere is graded
// at its pole, see the .geo). The force is the one on the slave body, so it changes sign.
// Measured (level 2, mesh parameter ratio = 2): F = 2.509e-3 / -2.540e-3, radius 0.139 / 0.167 for a = 0.151 /
// 0.151; p_max / p0 = 1.29 / 1.06 -- the block is not graded at ratio 2 (edges ~0.25 near the contact, see the
// .geo) and nodal peak values scatter, so radius and p_max are only checked loosely.
TEST(TwoBodyHertz, SphereOnBlockEitherSideIsSlave) {
  const grid::GridHierarchy h = load_hierarchy("hertz_sphere_on_block.geo", 2, {{"ratio", 2}});
  const Solution a = solve_level(h, 2, sphere_on_block(false)), b = solve_level(h, 2, sphere_on_block(true));
  const ContactSummary &ca = a.contact.value(), &cb = b.contact.value();
  const double Fa = ca.total_force[2], Fb = cb.total_force[2];
  std::printf("sphere on block, ratio 2: F %.6g / %.6g, p_max %.5g / %.5g, radius %.4g / %.4g, iterations %d / %d\n",
              Fa, Fb, ca.max_pressure, cb.max_pressure, ca.contact_radius, cb.contact_radius, a.result.iterations,
              b.result.iterations);
  EXPECT_GT(Fa, 0);
  EXPECT_NEAR(-Fb, Fa, 0.03 * Fa);
  for (const Solution* s : {&a, &b}) {
    const ContactSummary& c = *s->contact;
    const double F = std::fabs(c.total_force[2]);
    const double radius = std::cbrt(3 * F / (4 * kEstar)), p0 = 3 * F / (2 * M_PI * radius * radius);
    EXPECT_TRUE(s->result.converged) << s->result.reason;
    EXPECT_LE(s->result.iterations, 30);
    EXPECT_NEAR(c.contact_radius, radius, 0.03);  // half the block's mesh size (~0.06)
    EXPECT_NEAR(c.max_pressure, p0, 0.4 * p0);
  }
}

// ---- Glued V-cycle rate ------------------------------------------------------------------------------------------

/// The glued manufactured problem in 2D: u = (sin πx sin πy, 0) on the unit square of two glued parts
/// (data/glued_blocks_2d.geo, 3 and 7 divisions), the body force that makes it exact, u = 0 on the boundary (the
/// interface rim nodes on it carry no multiplier); dual basis, relative correction 1e-12.
TwoBodySetup glued_manufactured_2d() {
  const double lambda = 0.3 / (1.3 * 0.4), mu = 1.0 / 2.6;
  char fx[96], fy[96];  // −div σ = −(λ + μ) ∇ div u − μ Δu
  std::snprintf(fx, sizeof fx, "pi^2*%.17g*sin(pi*x)*sin(pi*y)", lambda + 3 * mu);
  std::snprintf(fy, sizeof fy, "-pi^2*%.17g*cos(pi*x)*cos(pi*y)", lambda + mu);
  TwoBodySetup setup;
  for (const char* b : {"left", "right", "bottom", "top"}) setup.conditions.push_back(dirichlet(b, {0.0, 0.0}));
  setup.body_force = VectorExpression({Expression(fx), Expression(fy)});
  PairOptions pair{"upper_interface", "lower_interface", true, {}};
  pair.mortar.boundary = transfer::SurfaceBoundary::remove;
  setup.pairs = {pair};
  setup.stop.tolerance = 1e-12;
  setup.stop.max_iterations = 300;
  return setup;
}

// The mortar basis change on every level (transfer/basis_change.hh, "Coarse levels") keeps the V-cycle rate level
// independent on glued interfaces. Measured 0.276, 0.335, 0.344 on levels 2, 4, 6 (iterations 21, 24, 24); with
// the change on the finest level only it was 0.28, 0.45, 0.65 (21, 32, 55 iterations), the W-cycle 0.24, 0.25, 0.25.
TEST(MortarConvergence, GluedVCycleRateIsLevelIndependent) {
  const grid::GridHierarchy h = load_hierarchy("glued_blocks_2d.geo", 6);
  const TwoBodySetup setup = glued_manufactured_2d();
  std::vector<double> rate;
  for (int level : {2, 4, 6}) {
    const Solution s = solve_level(h, level, setup);
    EXPECT_TRUE(s.result.converged) << s.result.reason;
    rate.push_back(s.result.rate);
    std::printf("glued manufactured 2D dual, V-cycle: level %d, %d iterations, rate %.3f\n", level, s.result.iterations,
                rate.back());
  }
  EXPECT_LE(rate[2], 0.38);
  EXPECT_LE((rate[2] - rate[0]) / 4, 0.03);  // per level, levels 2 to 6
  EXPECT_LE(rate[2] - rate[1], 0.03);        // levels 4 to 6
}

}  // namespace
}  // namespace cmg::contact
