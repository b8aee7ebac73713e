// contact/level_set_grid.hh: the level-set obstacle sampled on a regular grid
// (exact for planes, 2D grids, second-order interpolation error, sampling a
// triangulated surface), its file format round trip and malformed files.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "contact/level_set_grid.hh"
#include "contact/obstacle.hh"
#include "contact/surface_obstacle.hh"
#include "test_contact_obstacle_helpers.hh"

namespace cmg::contact {
namespace {

namespace fs = std::filesystem;
using grid::Point;
using namespace test;

// A per-process scratch directory, removed at exit.
fs::path scratch(const std::string& name) {
  static const ScratchDir dir("contactmg_test_level_set_grid");
  return dir.path / name;
}

TEST(LevelSetGrid, ReproducesPlaneExactly) {
  const Point n = unit({1, 2, -0.5}), p{0.1, 0.2, 0.3};
  const auto plane = make_plane_obstacle(p, {1, 2, -0.5});
  const LevelSetGridObstacle grid(*plane, {-1, -1, -0.5}, {1, 1.5, 0.7}, {7, 5, 3});
  EXPECT_EQ(grid.values().size(), 8u * 6u * 4u);
  std::mt19937 rng(8);
  std::uniform_real_distribution<double> u(0, 1);
  for (int i = 0; i < 2000; ++i) {
    const Point x{-1 + 2 * u(rng), -1 + 2.5 * u(rng), -0.5 + 1.2 * u(rng)};
    EXPECT_NEAR(grid.distance(x), plane->distance(x), 1e-12);
    const Point g = grid.gradient(x);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(g[k], n[k], 1e-12);
  }
  // Nodes, box faces and corners too.
  for (const Point& x : {Point{-1, -1, -0.5}, Point{1, 1.5, 0.7}, Point{1, 0.1, 0.2}, Point{-1 + 2.0 / 7, 0, 0}})
    EXPECT_NEAR(grid.distance(x), plane->distance(x), 1e-12);
  // Outside: distance to the box plus the value at the clamped point.
  const Point x{2, 0.3, 1.7}, xc{1, 0.3, 0.7};
  EXPECT_NEAR(grid.distance(x), norm(sub(x, xc)) + plane->distance(xc), 1e-12);
  const Point g = grid.gradient(x), away = unit(sub(x, xc));
  EXPECT_NEAR(g[0], away[0], 1e-12) << "clamped directions: only the box-distance part";
  EXPECT_NEAR(g[1], n[1], 1e-12);
  EXPECT_NEAR(g[2], away[2], 1e-12);
  EXPECT_NE(grid.describe().find("sampled from plane"), std::string::npos) << grid.describe();
}

TEST(LevelSetGrid, TwoDimensionalGridIgnoresZ) {
  const auto plane = make_plane_obstacle({0.1, 0.2, 0}, {1, -3, 0});
  const LevelSetGridObstacle grid(*plane, {-1, -1, 0}, {1, 1, 0}, {6, 9, 0});
  EXPECT_EQ(grid.values().size(), 7u * 10u);
  const Point n = unit({1, -3, 0});
  for (const Point& x : {Point{0.3, -0.7, 0}, Point{0.3, -0.7, 5}, Point{-0.99, 0.2, -3}}) {
    EXPECT_NEAR(grid.distance(x), plane->distance({x[0], x[1], 0}), 1e-12);
    const Point g = grid.gradient(x);
    EXPECT_NEAR(g[0], n[0], 1e-12);
    EXPECT_NEAR(g[1], n[1], 1e-12);
    EXPECT_EQ(g[2], 0.0);
  }
}

TEST(LevelSetGrid, SphereInterpolationErrorIsSecondOrder) {
  const Point c{0.05, 0.02, -0.03};
  const auto sphere = make_sphere_obstacle(c, 0.8);
  std::mt19937 rng(9);
  std::vector<Point> xs;
  for (int i = 0; i < 5000; ++i) xs.push_back(add(c, scaled(random_direction(rng), 0.5 + 0.6 * (i % 100) / 100.0)));
  std::vector<double> errors;
  for (int n : {12, 24, 48, 96}) {
    const LevelSetGridObstacle grid(*sphere, {-1.3, -1.3, -1.3}, {1.3, 1.3, 1.3}, {n, n, n});
    double e = 0;
    for (const auto& x : xs) e = std::max(e, std::abs(grid.distance(x) - sphere->distance(x)));
    errors.push_back(e);
  }
  for (std::size_t l = 1; l < errors.size(); ++l) {
    EXPECT_GT(errors[l - 1] / errors[l], 3.3) << "refinement " << l;
    EXPECT_LT(errors[l - 1] / errors[l], 4.7) << "refinement " << l;
  }
}

TEST(LevelSetGrid, FromTriangulatedSurface) {
  // Sampling the exact surface distance: at the nodes identical, between them
  // within the interpolation error.
  const TriangulatedSurfaceObstacle box(box_surface({0, 0, 0}, {1, 1, 1}));
  const LevelSetGridObstacle grid(box, {-0.5, -0.5, -0.5}, {1.5, 1.5, 1.5}, {8, 8, 8});
  EXPECT_EQ(grid.distance({0.25, 0.5, 1.25}), box.distance({0.25, 0.5, 1.25}));
  EXPECT_NEAR(grid.distance({0.4, 0.6, 1.3}), 0.3, 1e-12) << "linear above the face centre region";
}

TEST(LevelSetGrid, WriteReadRoundTripIsBitIdentical) {
  const auto sphere = make_sphere_obstacle({0.1, 0.2, 0.3}, 0.7);
  for (const std::array<int, 3> cells : {std::array{5, 4, 3}, std::array{6, 7, 0}}) {
    const Point upper{1.1, 1.3, cells[2] ? 1.7 : -0.3};
    const LevelSetGridObstacle grid(*sphere, {-1.05, -0.9, -0.3}, upper, cells);
    const auto path = scratch("grid.txt");
    grid.write(path);
    const auto back = LevelSetGridObstacle::read(path);
    EXPECT_EQ(back.lower(), grid.lower());
    EXPECT_EQ(back.upper(), grid.upper());
    EXPECT_EQ(back.cells(), grid.cells());
    ASSERT_EQ(back.values().size(), grid.values().size());
    EXPECT_EQ(std::memcmp(back.values().data(), grid.values().data(), grid.values().size() * sizeof(double)), 0);
    EXPECT_EQ(back.distance({0.3, 0.1, 0.2}), grid.distance({0.3, 0.1, 0.2}));
    EXPECT_NE(back.describe().find("read from " + path.string()), std::string::npos);
    std::ifstream in(path);
    std::string first;
    std::getline(in, first);
    EXPECT_EQ(first, "contactmg-level-set 1");
  }
}

TEST(LevelSetGrid, MalformedFilesAreRejectedWithTheLine) {
  const auto path = scratch("bad_grid.txt");
  const std::string head = "contactmg-level-set 1\nlower 0 0 0\nupper 1 1 1\ncells 1 1 1\n";
  const std::string values8 = "0 1 2 3\n4 5 6 7\n";
  auto error = [&](const std::string& text) {
    write_text(path, text);
    return message_of([&] { LevelSetGridObstacle::read(path); });
  };
  write_text(path, head + values8);
  EXPECT_NO_THROW(LevelSetGridObstacle::read(path)) << "the well-formed file reads";
  const std::string p = path.string();
  EXPECT_CONTAINS(error(""), p + ":1: expected the header");
  EXPECT_CONTAINS(error("contactmg-level-set 2\n" + head.substr(22) + values8), p + ":1: expected the header");
  EXPECT_CONTAINS(error("contactmg-level-set 1\nlower 0 0\nupper 1 1 1\ncells 1 1 1\n" + values8),
                  p + ":2: missing lower z");
  EXPECT_CONTAINS(error("contactmg-level-set 1\nlower 0 0 0\nupper 1 x 1\ncells 1 1 1\n" + values8),
                  p + ":3: malformed upper y 'x'");
  EXPECT_CONTAINS(error("contactmg-level-set 1\nlower 0 0 0\nupper 1 0 1\ncells 1 1 1\n" + values8), p + ":3: upper");
  EXPECT_CONTAINS(error("contactmg-level-set 1\nlower 0 0 0\nupper 1 1 1\ncells 1 -1 1\n" + values8),
                  p + ":4: cell counts");
  EXPECT_CONTAINS(error("contactmg-level-set 1\nlower 0 0 0\nupper 1 1 1\ncells 1 1 1 1\n" + values8),
                  p + ":4: unexpected '1'");
  EXPECT_CONTAINS(error("contactmg-level-set 1\nupper 1 1 1\n"), p + ":2: expected 'lower ...'");
  EXPECT_CONTAINS(error(head + "0 1 2 3\n4 5 6\n"), p + ":6: 7 values, expected (nx+1)(ny+1)(nz+1) = 8");
  EXPECT_CONTAINS(error(head + values8 + "8\n"), p + ":7: more than the 8 values");
  EXPECT_CONTAINS(error(head + "0 1 2 3\n4 nan 6 7\n"), p + ":6: non-finite value 'nan'");
  EXPECT_CONTAINS(error(head + "0 1 2 3\n4 5 6 1e999\n"), p + ":6: malformed value '1e999'");
  EXPECT_CONTAINS(error(head + "0 1 2 3\n4 5 6 7x\n"), p + ":6: malformed value '7x'");
  EXPECT_CONTAINS(error("contactmg-level-set 1\nlower 0 0 0\nupper 1 1 1\ncells 1000000 1000000 1000000\n"),
                  p + ":4: more than");
  EXPECT_CONTAINS(message_of([&] { LevelSetGridObstacle::read(scratch("none.txt")); }), "cannot open");
  const auto plane = make_plane_obstacle({0, 0, 0}, {0, 0, 1});
  EXPECT_CONTAINS(message_of([&] { LevelSetGridObstacle(*plane, {0, 0, 0}, {1, 1, 1}, {0, 1, 1}); }), "cell counts");
  EXPECT_CONTAINS(message_of([&] { LevelSetGridObstacle(*plane, {0, 0, 0}, {1, 1, 1}, {1, 1, 0}); }), "2D grid");
  EXPECT_CONTAINS(message_of([&] { LevelSetGridObstacle(*plane, {0, 0, 0}, {1, -1, 1}, {1, 1, 1}); }), "must exceed");
  EXPECT_CONTAINS(message_of([&] {
                    LevelSetGridObstacle(*plane, {-1e308, 0, 0}, {1e308, 1, 1}, {1, 1, 1});
                  }),
                  "cell size");
}

}  // namespace
}  // namespace cmg::contact
