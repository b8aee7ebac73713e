// Large-deformation runs through `contactmg run` (apps/large_deformation_run.hh):
// the homogeneous neo-Hooke compression example against its closed form, the
// report's per-load-step figures, and the input the loop cannot take yet.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>
#include <vector>

#include "apps/json.hh"
#include "apps/parameters.hh"
#include "test_apps_run.hh"

using namespace cmg::apps;

namespace {

TEST(LargeDeformationRun, CompressionExampleMatchesTheClosedForm) {
  const Json r = test::run_parameters("compression_neo_hooke.toml", {"mesh.levels=1"});
  ASSERT_TRUE(r.at("converged").boolean());
  const Json& level = r.at("levels").at(0);
  EXPECT_EQ(level.at("solver").string(), "trust-region/tnnmg");
  const Json& ld = level.at("large_deformation");
  const Json& steps = ld.at("load_steps");
  ASSERT_EQ(steps.size(), 10u);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_LE(steps.at(k).at("outer_iterations").number(), 15);
    EXPECT_EQ(steps.at(k).at("infeasibility").number(), 0.0);
  }
  const Json& last = steps.at(steps.size() - 1);
  EXPECT_NEAR(last.at("load").number(), 1.0, 1e-12);
  EXPECT_NEAR(last.at("contact_force").at(2).number(), -0.935352, 1e-6);
  // The exact expressions carry 6 digits: s - 1 = 0.210767 to 5e-7.
  EXPECT_LT(r.at("result").at("verification").at("max_nodal_error").number(), 1e-6);
  // Halfway (lambda1 = 0.75 at load 0.5) the force is the closed form's too.
  const Json& half = steps.at(4);
  EXPECT_NEAR(half.at("load").number(), 0.5, 1e-12);
  EXPECT_NEAR(half.at("contact_force").at(2).number(), -0.317401, 2e-6);
}

TEST(LargeDeformationRun, WhatTheLoopCannotTakeIsAnError) {
  // A moving obstacle needs a large-deformation material.
  std::string e = test::input_error_of("compression_neo_hooke.toml", {"materials.body.model=\"linear\""});
  EXPECT_NE(e.find("[obstacle]: translation, path and rotation_angle move the obstacle"), std::string::npos) << e;
  // Unknown models are refused by the key's choices.
  e = test::input_error_of("compression_neo_hooke.toml", {"materials.body.model=\"mooney\""});
  EXPECT_NE(e.find("model"), std::string::npos) << e;
  EXPECT_NE(e.find("neo-hooke"), std::string::npos) << e;
  // A pair whose surfaces are apart (the top face as slave): the pair's key and why.
  std::ifstream in(std::string(CONTACTMG_DATA_DIR) + "/two_blocks_neo_hooke.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  for (const auto& [from, to] : std::vector<std::pair<std::string, std::string>>{
           {"slave = \"upper_interface\"", "slave = \"top\""},
           {"file = \"", "file = \"" + std::string(CONTACTMG_DATA_DIR) + "/"}}) {
    ASSERT_NE(text.find(from), std::string::npos) << from;
    text.replace(text.find(from), from.size(), to);
  }
  const std::string variant = (std::filesystem::temp_directory_path() / "two_blocks_apart.toml").string();
  std::ofstream(variant) << text;
  e = test::input_error_of(variant, {});
  EXPECT_NE(e.find("contact.pair[0]"), std::string::npos) << e;
  EXPECT_NE(e.find("never come within the search distance"), std::string::npos) << e;
}

TEST(LargeDeformationRun, CompressionThroughAnStlPlatenAndALevelSetGrid) {
  // The same closed form with the obstacle a triangulated box
  // (obstacles/platen.stl) and that box's distance sampled on a grid.
  const std::vector<std::vector<std::string>> variants{
      {}, {"obstacle.grid_cells=[6,6,6]", "obstacle.grid_lower=[-1,-1,0]", "obstacle.grid_upper=[2,2,1.5]"}};
  for (const auto& sets : variants) {
    std::vector<std::string> all = sets;
    all.push_back("mesh.levels=1");
    const Json r = test::run_parameters("compression_neo_hooke_stl.toml", all);
    ASSERT_TRUE(r.at("converged").boolean());
    const Json& steps = r.at("levels").at(0).at("large_deformation").at("load_steps");
    EXPECT_NEAR(steps.at(steps.size() - 1).at("contact_force").at(2).number(), -0.935352, 1e-6);
    EXPECT_NEAR(steps.at(4).at("contact_force").at(2).number(), -0.317401, 2e-6);
    EXPECT_LT(r.at("result").at("verification").at("max_nodal_error").number(), 1e-6);
  }
}

TEST(LargeDeformationRun, ASlidingCylinderLeavesNoMemory) {
  // sliding_cylinder_neo_hooke.toml: pressed in until t = 0.25, then slid
  // from x = -1.2 to 1.2. Frictionless hyperelastic contact is path
  // independent and the block is symmetric about x = 0, so load step i
  // (t = (i + 1) / 20) and step 23 - i (at -x) are mirror images.
  const Json r = test::run_parameters("sliding_cylinder_neo_hooke.toml", {"mesh.levels=1"});
  ASSERT_TRUE(r.at("converged").boolean());
  const Json& steps = r.at("levels").at(0).at("large_deformation").at("load_steps");
  ASSERT_EQ(steps.size(), 20u);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_LE(steps.at(k).at("outer_iterations").number(), 15) << "load step " << k;
    EXPECT_EQ(steps.at(k).at("halvings_before").number(), 0) << "load step " << k;
    EXPECT_GT(steps.at(k).at("active_nodes").number(), 0) << "load step " << k;
  }
  for (std::size_t i = 4; i < 20; ++i) {
    const Json &a = steps.at(i), &b = steps.at(23 - i);
    const double fz = a.at("contact_force").at(2).number();
    EXPECT_NEAR(a.at("load").number() + b.at("load").number(), 1.25, 1e-12);
    EXPECT_NEAR(b.at("contact_force").at(2).number(), fz, 1e-6 * std::abs(fz)) << "load step " << i;
    EXPECT_NEAR(b.at("contact_force").at(0).number(), -a.at("contact_force").at(0).number(), 1e-6 * std::abs(fz))
        << "load step " << i;
    EXPECT_NEAR(b.at("energy").number(), a.at("energy").number(), 1e-9 * a.at("energy").number());
  }
  EXPECT_NEAR(steps.at(19).at("contact_force").at(2).number(), -0.129696, 1e-6);  // as measured on level 1
}

TEST(LargeDeformationRun, IroningPressesInAndSlidesThroughEveryLoadStep) {
  // ironing_neo_hooke.toml on a coarse mesh: the die is pressed in until
  // t = 0.2 (centre at x = 3) and slid to x = 6 at t = 1, the mirror image
  // about the slab's middle x = 4.5. Frictionless contact has no memory, so
  // the two states are mirror images up to the unstructured meshes'
  // asymmetry: the same vertical force and energy, opposite horizontal
  // forces (the slab's short side pushes back).
  const Json r = test::run_parameters("ironing_neo_hooke.toml",
                                      {"mesh.parameters={h = 1.0, hd = 1.2, xc = 3, gap = 0.01}", "load.steps=10"});
  ASSERT_TRUE(r.at("converged").boolean());
  const Json& steps = r.at("levels").at(0).at("large_deformation").at("load_steps");
  ASSERT_EQ(steps.size(), 10u);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_EQ(steps.at(k).at("halvings_before").number(), 0) << "load step " << k;
    EXPECT_LE(steps.at(k).at("outer_iterations").number(), 40) << "load step " << k;  // measured: at most 29
    EXPECT_GT(steps.at(k).at("pair_touching_nodes").at(0).number(), 10) << "load step " << k;
  }
  const Json &pressed = steps.at(1), &slid = steps.at(9);
  ASSERT_NEAR(pressed.at("load").number(), 0.2, 1e-12);
  const double fz = pressed.at("pair_force").at(0).at(2).number();
  EXPECT_LT(fz, -5.0);  // the die pushes the slab down (measured: -6.34)
  EXPECT_NEAR(slid.at("pair_force").at(0).at(2).number(), fz, 0.02 * std::abs(fz));
  EXPECT_NEAR(slid.at("energy").number(), pressed.at("energy").number(), 0.02 * pressed.at("energy").number());
  EXPECT_GT(pressed.at("pair_force").at(0).at(0).number(), 0.0);
  EXPECT_LT(slid.at("pair_force").at(0).at(0).number(), 0.0);
}

TEST(LargeDeformationRun, AGluedTwoMaterialBeamBendsToAQuarterCircle) {
  // glued_bending_neo_hooke.toml: the right end plate turned by 90° along
  // the arc of pure bending; the tie of the non-matching interface holds
  // (glued pairs are equalities of the inner problem, not trust-region
  // bounded), so every load step converges quadratically.
  const Json r = test::run_parameters("glued_bending_neo_hooke.toml", {});
  ASSERT_TRUE(r.at("converged").boolean());
  const Json& steps = r.at("levels").at(0).at("large_deformation").at("load_steps");
  ASSERT_EQ(steps.size(), 12u);
  for (std::size_t k = 0; k < steps.size(); ++k) {
    EXPECT_LE(steps.at(k).at("outer_iterations").number(), 8) << "load step " << k;  // measured: 4-6
    EXPECT_EQ(steps.at(k).at("halvings_before").number(), 0) << "load step " << k;
  }
  // Measured: 0.0531085 (3 : 5 divisions), 0.0524570 (5 : 5), 0.0517041
  // (5 : 8); Euler-Bernoulli's E I κ² L / 2 for the composite section, 0.047,
  // leaves out the end plates' constraint on the cross-section.
  EXPECT_NEAR(steps.at(11).at("energy").number(), 0.0531085, 1e-6);
}

TEST(LargeDeformationRun, TwoHemispheresPressedTogether) {
  // two_hemispheres_neo_hooke.toml at a small approach on a coarse mesh
  // (the shipped large compression takes minutes: see the file): the force
  // is along the axis of symmetry up to the meshes' asymmetry.
  const Json r =
      test::run_parameters("two_hemispheres_neo_hooke.toml",
                           {"mesh.parameters={h = 0.4, hl = 0.35, gap = 0.01}", "boundary.1.z=-0.1", "load.steps=3"});
  ASSERT_TRUE(r.at("converged").boolean());
  const Json& steps = r.at("levels").at(0).at("large_deformation").at("load_steps");
  ASSERT_EQ(steps.size(), 3u);
  double last = 0.0;
  for (std::size_t k = 0; k < steps.size(); ++k) {
    const Json& f = steps.at(k).at("pair_force").at(0);
    const double fz = f.at(2).number();
    EXPECT_LT(fz, last) << "load step " << k;  // the force grows with the approach (measured: -0.019 at the end)
    EXPECT_LT(std::hypot(f.at(0).number(), f.at(1).number()), 0.05 * std::abs(fz)) << "load step " << k;
    EXPECT_GE(steps.at(k).at("pair_touching_nodes").at(0).number(), 1) << "load step " << k;
    last = fz;
  }
}

TEST(LargeDeformationRun, CompressionThroughAGmshSurfaceMesh) {
  // The platen as a gmsh model (obstacles/platen.geo, meshed on reading):
  // its boundary triangles are the obstacle; the same closed form.
  const Json r = test::run_parameters("compression_neo_hooke_stl.toml", {"mesh.levels=1", "obstacle.type=\"surface\"",
                                                                         "obstacle.file=\"obstacles/platen.geo\""});
  ASSERT_TRUE(r.at("converged").boolean());
  const Json& steps = r.at("levels").at(0).at("large_deformation").at("load_steps");
  EXPECT_NEAR(steps.at(steps.size() - 1).at("contact_force").at(2).number(), -0.935352, 1e-6);
  EXPECT_LT(r.at("result").at("verification").at("max_nodal_error").number(), 1e-6);
  // An open gmsh surface is refused like an open .stl, naming its edge.
  const std::string e = test::input_error_of("compression_neo_hooke_stl.toml",
                                             {"obstacle.type=\"surface\"", "obstacle.file=\"bad/open_platen.geo\""});
  EXPECT_NE(e.find("open_platen.geo"), std::string::npos) << e;
  EXPECT_NE(e.find("open surface"), std::string::npos) << e;
}

// A boundary moved rigidly (the ironing die's top): its keys are checked
// where they are read, naming the entry.
TEST(LargeDeformationRun, ABoundaryMotionIsCheckedByName) {
  std::string e = test::input_error_of("ironing_neo_hooke.toml", {"boundary.1.x=0.0"});
  EXPECT_NE(e.find("boundary[1]"), std::string::npos) << e;
  EXPECT_NE(e.find("either the displacement components x, y, z or a rigid motion"), std::string::npos) << e;
  e = test::input_error_of("ironing_neo_hooke.toml", {"boundary.1.path=[0.2, 0, 0]"});
  EXPECT_NE(e.find("3 numbers: expected knots of four"), std::string::npos) << e;
  e = test::input_error_of("ironing_neo_hooke.toml", {"boundary.1.path=[0.5, 0, 0, -1, 0.9, 1, 0, -1]"});
  EXPECT_NE(e.find("its last knot must be at load 1"), std::string::npos) << e;
  e = test::input_error_of("ironing_neo_hooke.toml",
                           {"boundary.1.rotation_angle=30", "boundary.1.rotation_axis=[0,0,0]"});
  EXPECT_NE(e.find("the rotation axis must be a non-zero vector"), std::string::npos) << e;
}

TEST(LargeDeformationRun, BadObstaclesAreErrors) {
  // An open surface names its edge and facet.
  std::string e = test::input_error_of("compression_neo_hooke_stl.toml", {"obstacle.file=\"bad/open_platen.stl\""});
  EXPECT_NE(e.find("open_platen.stl"), std::string::npos) << e;
  EXPECT_NE(e.find("open surface: edge"), std::string::npos) << e;
  EXPECT_NE(e.find("belongs to facet"), std::string::npos) << e;
  e = test::input_error_of("compression_neo_hooke_stl.toml", {"obstacle.file=\"obstacles/missing.stl\""});
  EXPECT_NE(e.find("missing.stl"), std::string::npos) << e;
  // A body that starts inside the obstacle: how many nodes, how deep, where.
  e = test::input_error_of("compression_neo_hooke.toml", {"obstacle.point=[0,0,0.9]", "mesh.levels=1"});
  EXPECT_NE(e.find("penetrates the body in the initial configuration at 25 nodes"), std::string::npos) << e;
  EXPECT_NE(e.find("deepest by 0.1 at node"), std::string::npos) << e;
  // A sampling grid needs its corners; a key of another obstacle type is refused.
  e = test::input_error_of("compression_neo_hooke_stl.toml", {"obstacle.grid_cells=[4,4,4]"});
  EXPECT_NE(e.find("grid_lower and grid_upper"), std::string::npos) << e;
  e = test::input_error_of("compression_neo_hooke_stl.toml", {"obstacle.radius=2"});
  EXPECT_NE(e.find("'obstacle.radius' is not used"), std::string::npos) << e;
  // Newton is an outer loop of large-deformation runs only.
  e = test::input_error_of("hertz_sphere.toml", {"solver.outer=\"newton\""});
  EXPECT_NE(e.find("outer = \"newton\" is the outer loop of large-deformation runs"), std::string::npos) << e;
}

}  // namespace
