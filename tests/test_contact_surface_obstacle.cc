// contact/surface_obstacle.hh: signed distance to closed triangulated surfaces
// (exact against analytic and brute-force distances, signs at edges and
// vertices, convergence on icospheres, concurrent queries), STL input and its
// errors, and the closed-surface validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "contact/surface_obstacle.hh"
#include "test_contact_obstacle_helpers.hh"

namespace cmg::contact {
namespace {

namespace fs = std::filesystem;
using grid::Point;
using namespace test;

// A per-process scratch directory, removed at exit.
fs::path scratch(const std::string& name) {
  static const ScratchDir dir("contactmg_test_surface_obstacle");
  return dir.path / name;
}

// --- surfaces built by the tests -------------------------------------------

// Exact signed distance of an axis-aligned box.
double box_sdf(const Point& x, const Point& lo, const Point& hi) {
  Point q;
  for (int j = 0; j < 3; ++j) q[j] = std::abs(x[j] - 0.5 * (lo[j] + hi[j])) - 0.5 * (hi[j] - lo[j]);
  const Point out{std::max(q[0], 0.0), std::max(q[1], 0.0), std::max(q[2], 0.0)};
  return norm(out) + std::min(std::max({q[0], q[1], q[2]}), 0.0);
}

// Orients every facet of a surface star-shaped around `centre` outward.
void orient_from(TriangulatedSurface& s, const Point& centre) {
  for (auto& t : s.triangles) {
    const Point& a = s.points[t[0]];
    const Point n = cross(sub(s.points[t[1]], a), sub(s.points[t[2]], a));
    if (dot(n, sub(a, centre)) < 0) std::swap(t[1], t[2]);
  }
}

// Orients facets 4i..4i+3 (the faces of one tetrahedron) outward.
void orient_from_each_tetrahedron(TriangulatedSurface& s) {
  for (std::size_t f = 0; f < s.triangles.size(); ++f) {
    Point centroid{0, 0, 0};
    for (std::size_t g = f / 4 * 4; g < f / 4 * 4 + 4; ++g)
      for (int v : s.triangles[g]) centroid = add(centroid, scaled(s.points[v], 1.0 / 12));
    auto& t = s.triangles[f];
    const Point& a = s.points[t[0]];
    if (dot(cross(sub(s.points[t[1]], a), sub(s.points[t[2]], a)), sub(a, centroid)) < 0) std::swap(t[1], t[2]);
  }
}

// Regular tetrahedron with the given centre and circumradius √3·scale.
TriangulatedSurface tetrahedron(const Point& centre, double scale) {
  TriangulatedSurface s;
  for (const Point& p : {Point{1, 1, 1}, Point{1, -1, -1}, Point{-1, 1, -1}, Point{-1, -1, 1}})
    s.points.push_back(add(centre, scaled(p, scale)));
  s.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}};
  orient_from(s, centre);
  s.source = "tetrahedron";
  return s;
}

// Icosahedron subdivided `levels` times, vertices projected to the sphere.
TriangulatedSurface icosphere(double radius, const Point& centre, int levels) {
  const double phi = (1 + std::sqrt(5.0)) / 2;
  std::vector<Point> p = {{-1, phi, 0},  {1, phi, 0},  {-1, -phi, 0}, {1, -phi, 0}, {0, -1, phi},  {0, 1, phi},
                          {0, -1, -phi}, {0, 1, -phi}, {phi, 0, -1},  {phi, 0, 1},  {-phi, 0, -1}, {-phi, 0, 1}};
  for (auto& q : p) q = unit(q);
  std::vector<std::array<int, 3>> t = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                                       {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                                       {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                                       {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto middle = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto [it, fresh] = mid.emplace(key, static_cast<int>(p.size()));
      if (fresh) p.push_back(unit(scaled(add(p[a], p[b]), 0.5)));
      return it->second;
    };
    std::vector<std::array<int, 3>> finer;
    finer.reserve(4 * t.size());
    for (const auto& f : t) {
      const int ab = middle(f[0], f[1]), bc = middle(f[1], f[2]), ca = middle(f[2], f[0]);
      finer.push_back({f[0], ab, ca});
      finer.push_back({f[1], bc, ab});
      finer.push_back({f[2], ca, bc});
      finer.push_back({ab, bc, ca});
    }
    t = std::move(finer);
  }
  TriangulatedSurface s;
  for (const auto& q : p) s.points.push_back(add(centre, scaled(q, radius)));
  s.triangles = std::move(t);
  orient_from(s, centre);
  s.source = "icosphere";
  return s;
}

// The largest angle an edge subtends at the centre.
double max_edge_angle(const TriangulatedSurface& s, const Point& centre) {
  double theta = 0;
  for (const auto& t : s.triangles)
    for (int k = 0; k < 3; ++k) {
      const Point a = unit(sub(s.points[t[k]], centre)), b = unit(sub(s.points[t[(k + 1) % 3]], centre));
      theta = std::max(theta, std::acos(std::clamp(dot(a, b), -1.0, 1.0)));
    }
  return theta;
}

// Closest point on triangle abc (Ericson, Real-Time Collision Detection 5.1.5).
Point closest_on_triangle(const Point& p, const Point& a, const Point& b, const Point& c) {
  const Point ab = sub(b, a), ac = sub(c, a), ap = sub(p, a);
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Point bp = sub(p, b);
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return add(a, scaled(ab, d1 / (d1 - d3)));
  const Point cp = sub(p, c);
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return add(a, scaled(ac, d2 / (d2 - d6)));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) return add(b, scaled(sub(c, b), (d4 - d3) / ((d4 - d3) + (d5 - d6))));
  const double denominator = 1 / (va + vb + vc);
  return add(a, add(scaled(ab, vb * denominator), scaled(ac, vc * denominator)));
}

double brute_force_distance(const TriangulatedSurface& s, const Point& x) {
  double d = 1e300;
  for (const auto& t : s.triangles)
    d = std::min(d, norm(sub(x, closest_on_triangle(x, s.points[t[0]], s.points[t[1]], s.points[t[2]]))));
  return d;
}

// --- STL writers -------------------------------------------------------------

Point facet_normal(const TriangulatedSurface& s, const std::array<int, 3>& t) {
  return unit(cross(sub(s.points[t[1]], s.points[t[0]]), sub(s.points[t[2]], s.points[t[0]])));
}

void write_ascii_stl(const fs::path& path, const TriangulatedSurface& s) {
  std::FILE* f = std::fopen(path.c_str(), "w");
  ASSERT_NE(f, nullptr);
  std::fprintf(f, "solid test\n");
  for (const auto& t : s.triangles) {
    const Point n = facet_normal(s, t);
    std::fprintf(f, "  facet normal %.17g %.17g %.17g\n    outer loop\n", n[0], n[1], n[2]);
    for (int v : t) std::fprintf(f, "      vertex %.17g %.17g %.17g\n", s.points[v][0], s.points[v][1], s.points[v][2]);
    std::fprintf(f, "    endloop\n  endfacet\n");
  }
  std::fprintf(f, "endsolid test\n");
  std::fclose(f);
}

void write_binary_stl(const fs::path& path, const TriangulatedSurface& s, const char* header = "binary test") {
  std::ofstream out(path, std::ios::binary);
  char h[80] = {};
  std::memcpy(h, header, std::min(std::strlen(header), sizeof h));
  out.write(h, 80);
  const std::uint32_t n = static_cast<std::uint32_t>(s.triangles.size());
  out.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : s.triangles) {
    const Point nn = facet_normal(s, t);
    float v[12];
    for (int j = 0; j < 3; ++j) v[j] = static_cast<float>(nn[j]);
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j) v[3 + 3 * k + j] = static_cast<float>(s.points[t[k]][j]);
    out.write(reinterpret_cast<const char*>(v), sizeof v);
    const std::uint16_t attribute = 0;
    out.write(reinterpret_cast<const char*>(&attribute), 2);
  }
}

// ============================================================================
// Icospheres: bounds, signs, convergence
// ============================================================================

TEST(SurfaceObstacle, IcosphereDistanceWithinPolyhedralBounds) {
  // Inscribed polyhedron P: B(R cos θ) ⊂ P ⊂ B(R) for the largest edge angle
  // θ, so signed distances satisfy 0 <= d_P − (|x−c| − R) <= R(1 − cos θ).
  const double R = 1.5;
  const Point c{0.3, -0.2, 0.1};
  const auto s = icosphere(R, c, 3);
  const double bound = R * (1 - std::cos(max_edge_angle(s, c)));
  const TriangulatedSurfaceObstacle obstacle(s);
  std::mt19937 rng(1);
  for (int i = 0; i < 500; ++i) {
    const Point u = random_direction(rng);
    for (double f : {0.0, 0.5, 0.99, 1.01, 2.0, 0.2 + 0.01 * i}) {
      const Point x = add(c, scaled(u, f * R));
      const double d = obstacle.distance(x);
      const double error = d - (f * R - R);
      EXPECT_GE(error, -1e-12) << "f = " << f;
      EXPECT_LE(error, bound + 1e-12) << "f = " << f;
      if (f == 0.5 || f == 0.99) {
        EXPECT_LT(d, 0) << "inside at " << f << " R";
      }
      if (f == 1.01 || f == 2.0) {
        EXPECT_GT(d, 0) << "outside at " << f << " R";
      }
      if (f > 0) {
        const Point g = obstacle.gradient(x);
        EXPECT_NEAR(norm(g), 1.0, 1e-12);
        EXPECT_GT(dot(g, u), 0.9) << "the gradient points away from the centre";
      }
    }
  }
}

TEST(SurfaceObstacle, IcosphereDistanceConvergesAtSecondOrder) {
  const double R = 1.0;
  const Point c{0.1, 0.2, -0.3};
  std::mt19937 rng(2);
  std::vector<Point> xs;
  for (int i = 0; i < 4000; ++i) xs.push_back(add(c, scaled(random_direction(rng), R * (i % 2 ? 1.3 : 0.8))));
  std::vector<double> errors;
  for (int level = 1; level <= 5; ++level) {
    const TriangulatedSurfaceObstacle obstacle(icosphere(R, c, level));
    double sum = 0;
    for (const auto& x : xs) sum += std::abs(obstacle.distance(x) - (norm(sub(x, c)) - R));
    errors.push_back(sum / xs.size());
  }
  for (std::size_t l = 1; l < errors.size(); ++l) {
    const double ratio = errors[l - 1] / errors[l];
    EXPECT_GT(ratio, 3.4) << "level " << l + 1;
    EXPECT_LT(ratio, 4.6) << "level " << l + 1;
  }
}

// ============================================================================
// Box, tetrahedron, L prism: exact distances and signs
// ============================================================================

TEST(SurfaceObstacle, BoxExactDistanceInBothOrientations) {
  const Point lo{0, 0, 0}, hi{2, 1, 1.5};
  for (bool outward : {true, false}) {
    const auto s = box_surface(lo, hi, outward);
    EXPECT_EQ(enclosed_volume(s) > 0, outward);
    const TriangulatedSurfaceObstacle obstacle(s);
    EXPECT_GT(enclosed_volume(obstacle.surface()), 0) << "oriented outward";
    EXPECT_EQ(obstacle.describe(), std::string("triangulated surface ") + s.source + " (12 facets)");
    // Named points: above face centres, beyond edges and corners, inside.
    const std::vector<Point> named = {
        {1, 0.5, 1.6},    {1, 0.5, -0.3},     {2.4, 0.5, 0.7},   {1, 0.5, 1.4},   {0.1, 0.5, 0.75},  // faces
        {2.3, 1.4, 0.75}, {1, -0.2, -0.2},    {2.1, 0.5, 1.6},   {2.3, 1.3, 0.7},                    // edges
        {2.2, 1.3, 1.9},  {-0.1, -0.1, -0.1}, {-1, 2, 3},                                            // corners
        {1, 0.5, 0.75},   {1.9, 0.9, 1.4},    {0.05, 0.5, 0.75}, {1.5, 0.95, 0.2}};                  // inside
    for (const auto& x : named) EXPECT_NEAR(obstacle.distance(x), box_sdf(x, lo, hi), 1e-14) << x[0] << " " << x[1];
    std::mt19937 rng(3);
    std::uniform_real_distribution<double> u(-1, 3);
    for (int i = 0; i < 3000; ++i) {
      const Point x{u(rng), u(rng) - 0.5, u(rng) - 0.25};
      EXPECT_NEAR(obstacle.distance(x), box_sdf(x, lo, hi), 1e-13);
    }
  }
}

TEST(SurfaceObstacle, BoxGradientMatchesCentralDifferences) {
  const Point lo{0, 0, 0}, hi{2, 1, 1.5};
  const TriangulatedSurfaceObstacle obstacle(box_surface(lo, hi));
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1, 3);
  int checked = 0;
  for (int i = 0; i < 3000; ++i) {
    const Point x{u(rng), u(rng) - 0.5, u(rng) - 0.25};
    // Away from the surface and from the medial axis (inside: the two
    // nearest faces at distinct distances).
    std::array<double, 6> faces{x[0] - lo[0], hi[0] - x[0], x[1] - lo[1], hi[1] - x[1], x[2] - lo[2], hi[2] - x[2]};
    std::sort(faces.begin(), faces.end());
    const double d = obstacle.distance(x);
    if (std::abs(d) < 1e-3 || (d < 0 && faces[1] - faces[0] < 1e-3)) continue;
    const Point g = obstacle.gradient(x);
    const double h = 1e-6;
    for (int k = 0; k < 3; ++k) {
      Point a = x, b = x;
      a[k] += h;
      b[k] -= h;
      EXPECT_NEAR(g[k], (box_sdf(a, lo, hi) - box_sdf(b, lo, hi)) / (2 * h), 1e-7);
      EXPECT_NEAR(g[k], (obstacle.distance(a) - obstacle.distance(b)) / (2 * h), 1e-7);
    }
    ++checked;
  }
  EXPECT_GT(checked, 2500);
}

TEST(SurfaceObstacle, BoxOnSurfaceGradientIsAngleWeightedPseudonormal) {
  const TriangulatedSurfaceObstacle obstacle(box_surface({0, 0, 0}, {1, 1, 1}));
  auto expect_unit = [&](const Point& x, const Point& n) {
    const Point g = obstacle.gradient(x), e = unit(n);
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(g[k], e[k], 1e-12) << "at " << x[0] << " " << x[1] << " " << x[2];
    EXPECT_NEAR(obstacle.distance(x), 0.0, 1e-15);
  };
  expect_unit({0.5, 0.5, 1}, {0, 0, 1});  // face
  expect_unit({1, 0.3, 1}, {1, 0, 1});    // edge: n_f + n_g
  expect_unit({0.2, 0, 0}, {0, -1, -1});  // edge
  // Corners: each of the three faces contributes a right angle, whether as one
  // triangle or split in two, so the pseudonormal is the diagonal (a plain
  // average of the incident triangle normals is not, at corners on a split).
  for (int i = 0; i < 8; ++i) {
    const Point x{double(i & 1), double((i >> 1) & 1), double((i >> 2) & 1)};
    expect_unit(x, {2 * x[0] - 1, 2 * x[1] - 1, 2 * x[2] - 1});
  }
}

TEST(SurfaceObstacle, SignsBeyondSharpEdgesAndVertices) {
  // Regular tetrahedron: the facet normals of an edge are 109.5° apart, so for
  // a point outside whose closest point is on the edge, (x − c)·n_f < 0 for
  // one of the two facets (the naive sign fails on whichever closest facet
  // the tree returns); the pseudonormal sign is right.
  const Point centre{0.1, -0.2, 0.3};
  const auto s = tetrahedron(centre, 0.7);
  const TriangulatedSurfaceObstacle obstacle(s);
  auto normal = [&](int f) { return facet_normal(s, s.triangles[f]); };
  int naive_wrong = 0;
  for (int f = 0; f < 4; ++f)
    for (int g = f + 1; g < 4; ++g) {
      std::vector<int> shared;
      for (int a : s.triangles[f])
        for (int b : s.triangles[g])
          if (a == b) shared.push_back(a);
      ASSERT_EQ(shared.size(), 2u);
      for (double along : {0.3, 0.5, 0.8}) {
        const Point e = add(scaled(s.points[shared[0]], 1 - along), scaled(s.points[shared[1]], along));
        for (double w : {0.02, 0.5, 0.98})
          for (double t : {1e-6, 1e-2, 0.5, 3.0}) {
            const Point dir = add(scaled(normal(f), 1 - w), scaled(normal(g), w));
            const Point x = add(e, scaled(dir, t));
            EXPECT_NEAR(obstacle.distance(x), t * norm(dir), 1e-14 + 1e-13 * t);
            const Point gr = obstacle.gradient(x);
            for (int k = 0; k < 3; ++k) EXPECT_NEAR(gr[k], unit(dir)[k], 1e-9);
            naive_wrong += dot(sub(x, e), normal(f)) < 0 || dot(sub(x, e), normal(g)) < 0;
            // Just inside below the edge: negative.
            const Point y = add(e, scaled(add(normal(f), normal(g)), -t * 1e-3));
            EXPECT_LT(obstacle.distance(y), 0);
          }
      }
    }
  EXPECT_GT(naive_wrong, 0) << "the test exercises cases the naive sign gets wrong";
  // Beyond each vertex, in directions dominated by one incident facet normal.
  for (int v = 0; v < 4; ++v) {
    std::vector<Point> n;
    for (int f = 0; f < 4; ++f)
      if (s.triangles[f][0] == v || s.triangles[f][1] == v || s.triangles[f][2] == v) n.push_back(normal(f));
    ASSERT_EQ(n.size(), 3u);
    for (const std::array<double, 3> w : {std::array{0.96, 0.02, 0.02}, std::array{0.02, 0.96, 0.02},
                                          std::array{0.02, 0.02, 0.96}, std::array{0.34, 0.33, 0.33}})
      for (double t : {1e-6, 0.1, 2.0}) {
        const Point dir = add(add(scaled(n[0], w[0]), scaled(n[1], w[1])), scaled(n[2], w[2]));
        const Point x = add(s.points[v], scaled(dir, t));
        EXPECT_NEAR(obstacle.distance(x), t * norm(dir), 1e-14 + 1e-13 * t);
        EXPECT_LT(obstacle.distance(add(s.points[v], scaled(sub(centre, s.points[v]), 1e-4))), 0);
      }
  }
}

TEST(SurfaceObstacle, NonConvexPrismMatchesBruteForce) {
  // The L-shaped prism {(x, y) in L} × [0, 1], L = [0,2]×[0,1] ∪ [0,1]×[0,2]:
  // a reflex edge along (1, 1, z). Magnitude against a brute-force minimum over
  // all facets, sign against the analytic inside test.
  Builder b;
  const std::vector<std::array<double, 2>> poly = {{0, 0}, {2, 0}, {2, 1}, {1, 1}, {1, 2}, {0, 2}};
  auto at = [&](int i, double z) { return Point{poly[i % 6][0], poly[i % 6][1], z}; };
  for (int i = 0; i < 6; ++i) b.quad(at(i, 0), at(i + 1, 0), at(i + 1, 1), at(i, 1));
  for (const auto& [i, j, k] : {std::array{3, 4, 5}, std::array{3, 5, 0}, std::array{3, 0, 1}, std::array{3, 1, 2}}) {
    b.triangle(at(i, 1), at(j, 1), at(k, 1));
    b.triangle(at(i, 0), at(k, 0), at(j, 0));
  }
  b.s.source = "L prism";
  const TriangulatedSurfaceObstacle obstacle(b.s);
  EXPECT_NEAR(enclosed_volume(obstacle.surface()), 3.0, 1e-14);
  auto inside = [](const Point& x) {
    return x[2] > 0 && x[2] < 1 &&
           ((x[0] > 0 && x[0] < 2 && x[1] > 0 && x[1] < 1) || (x[0] > 0 && x[0] < 1 && x[1] > 0 && x[1] < 2));
  };
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.5, 2.5), near(0.8, 1.2), z(-0.5, 1.5);
  for (int i = 0; i < 4000; ++i) {
    const Point x =
        i % 2 ? Point{u(rng), u(rng), z(rng)} : Point{near(rng), near(rng), z(rng)};  // half near the reflex edge
    const double exact = brute_force_distance(b.s, x);
    if (exact < 1e-9) continue;
    EXPECT_NEAR(obstacle.distance(x), inside(x) ? -exact : exact, 1e-13) << x[0] << " " << x[1] << " " << x[2];
  }
  // On the bisector of the reflex edge, outside: two closest points, one on
  // each face (the medial axis).
  for (double t : {1e-6, 0.05, 0.3}) EXPECT_NEAR(obstacle.distance({1 + t, 1 + t, 0.5}), t, 1e-14);
}

TEST(SurfaceObstacle, ConcurrentQueriesAgreeWithSequential) {
  const TriangulatedSurfaceObstacle obstacle(icosphere(1.0, {0, 0, 0}, 4));
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-2, 2);
  std::vector<Point> xs(4000);
  for (auto& x : xs) x = {u(rng), u(rng), u(rng)};
  std::vector<double> sequential(xs.size()), parallel(xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) sequential[i] = obstacle.distance(xs[i]);
  auto work = [&](std::size_t first) {
    for (std::size_t i = first; i < xs.size(); i += 2) parallel[i] = obstacle.distance(xs[i]);
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  EXPECT_EQ(sequential, parallel);
}

TEST(SurfaceObstacle, NonFiniteQueryGivesNaN) {
  const TriangulatedSurfaceObstacle obstacle(box_surface({0, 0, 0}, {1, 1, 1}));
  EXPECT_TRUE(std::isnan(obstacle.distance({std::nan(""), 0, 0})));
  EXPECT_TRUE(std::isnan(obstacle.gradient({0, HUGE_VAL, 0})[0]));
}

// ============================================================================
// STL files
// ============================================================================

TEST(SurfaceObstacleStl, AsciiAndBinaryRoundTrip) {
  const auto s = icosphere(1.25, {0.5, -1, 2}, 2);
  const auto ascii = scratch("sphere_ascii.stl"), binary = scratch("sphere_binary.stl"),
             solid_binary = scratch("sphere_solid_binary.stl");
  write_ascii_stl(ascii, s);
  write_binary_stl(binary, s);
  write_binary_stl(solid_binary, s, "solid but binary");  // a header starting with "solid" is common
  for (const auto& path : {ascii, binary, solid_binary}) {
    const bool exact = path == ascii;
    const auto r = read_stl(path);
    EXPECT_EQ(r.source, path.string());
    ASSERT_EQ(r.points.size(), s.points.size()) << "shared vertices merged";
    ASSERT_EQ(r.triangles.size(), s.triangles.size());
    for (std::size_t f = 0; f < s.triangles.size(); ++f)
      for (int k = 0; k < 3; ++k)
        for (int j = 0; j < 3; ++j) {
          const double want = s.points[s.triangles[f][k]][j];
          EXPECT_EQ(r.points[r.triangles[f][k]][j], exact ? want : double(float(want)));
        }
    validate_closed_surface(r);
    const TriangulatedSurfaceObstacle obstacle(r);
    EXPECT_EQ(obstacle.describe(), "triangulated surface " + path.string() + " (320 facets)");
  }
}

TEST(SurfaceObstacleStl, ShippedObstacles) {
  const std::string dir = std::string(CONTACTMG_DATA_DIR) + "/obstacles/";
  const TriangulatedSurfaceObstacle sphere(read_stl(dir + "sphere_r1_s3.stl"));
  EXPECT_EQ(sphere.surface().triangles.size(), 1280u);
  EXPECT_EQ(sphere.surface().points.size(), 642u);
  EXPECT_LT(sphere.distance({0, 0, 0}), -0.99);
  EXPECT_GE(sphere.distance({0, 0, 2}), 1.0 - 1e-12) << "the polyhedron is inside the unit ball";
  EXPECT_LE(sphere.distance({0, 0, 2}), 1.01) << "by at most the sagitta";
  const auto box = make_stl_obstacle(dir + "box.stl");
  EXPECT_NE(box->describe().find("(12 facets)"), std::string::npos);
  for (const Point& x : {Point{0.5, 0.3, 0.25}, Point{-1.9, 1.9, 0.01}, Point{0, 0, 1.5}}) {
    EXPECT_NEAR(box->distance(x), x[2], 1e-14) << "the top face is the plane z = 0";
    const Point g = box->gradient(x);
    EXPECT_NEAR(g[2], 1.0, 1e-14);
  }
  EXPECT_NEAR(box->distance({0, 0, -0.25}), -0.25, 1e-14);
}

TEST(SurfaceObstacleStl, BadFilesAreRejectedWithTheirName) {
  const auto missing = scratch("missing.stl");
  EXPECT_CONTAINS(message_of([&] { read_stl(missing); }), "cannot open");
  EXPECT_CONTAINS(message_of([&] { read_stl(missing); }), missing.string());

  const auto empty = scratch("empty.stl");
  write_text(empty, "");
  EXPECT_CONTAINS(message_of([&] { read_stl(empty); }), "empty");
  write_text(empty, "  \n\n");
  EXPECT_CONTAINS(message_of([&] { read_stl(empty); }), "empty");

  const auto text = scratch("text.stl");
  write_text(text, "this is not an STL file\n");
  EXPECT_CONTAINS(message_of([&] { read_stl(text); }), "not an STL");
  EXPECT_CONTAINS(message_of([&] { read_stl(text); }), text.string());

  const auto garbage = scratch("garbage.stl");
  std::mt19937 rng(7);
  std::string bytes(1000, '\0');
  for (auto& c : bytes) c = static_cast<char>(rng() & 0xff);
  write_text(garbage, bytes);
  EXPECT_CONTAINS(message_of([&] { read_stl(garbage); }), "not an STL");
  bytes.replace(0, 6, "solid ");
  write_text(garbage, bytes);
  EXPECT_CONTAINS(message_of([&] { read_stl(garbage); }), "not an STL");

  const auto truncated = scratch("truncated.stl");
  write_text(truncated, "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1 0 0\n");
  EXPECT_CONTAINS(message_of([&] { read_stl(truncated); }), "not a valid ASCII STL");

  const auto no_facets = scratch("no_facets.stl");
  write_text(no_facets, "solid x\nendsolid x\n");
  EXPECT_CONTAINS(message_of([&] { read_stl(no_facets); }), "no facets");
  write_binary_stl(no_facets, TriangulatedSurface{});
  EXPECT_CONTAINS(message_of([&] { read_stl(no_facets); }), "no facets");

  const auto degenerate = scratch("degenerate.stl");
  auto cube = box_surface({0, 0, 0}, {1, 1, 1});
  cube.triangles[1] = {cube.triangles[1][0], cube.triangles[1][1], cube.triangles[1][1]};  // repeated vertex
  write_ascii_stl(degenerate, cube);
  auto m = message_of([&] { read_stl(degenerate); });
  EXPECT_CONTAINS(m, "facet 2 is degenerate");
  EXPECT_CONTAINS(m, degenerate.string());
  Builder collinear;
  collinear.triangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0});
  collinear.triangle({0, 0, 0}, {1, 1, 1}, {2, 2, 2});
  write_ascii_stl(degenerate, collinear.s);
  m = message_of([&] { read_stl(degenerate); });
  EXPECT_CONTAINS(m, "facet 2 is degenerate (zero area): vertices (0,0,0), (1,1,1), (2,2,2)");

  const auto nan = scratch("nan.stl");
  write_binary_stl(nan, box_surface({0, 0, 0}, {1, 1, 1}));
  {
    std::fstream f(nan, std::ios::in | std::ios::out | std::ios::binary);
    const float bad = std::numeric_limits<float>::quiet_NaN();
    f.seekp(84 + 50 * 4 + 12 + 4);  // facet 5, first vertex, y
    f.write(reinterpret_cast<const char*>(&bad), 4);
  }
  EXPECT_CONTAINS(message_of([&] { read_stl(nan); }), "facet 5 has a non-finite vertex coordinate");
  const auto huge = scratch("huge.stl");
  write_text(huge,
             "solid x\nfacet normal 0 0 1\nouter loop\nvertex 0 0 0\nvertex 1e999 0 0\nvertex 0 1 0\n"
             "endloop\nendfacet\nendsolid x\n");
  m = message_of([&] { read_stl(huge); });  // CGAL's parser rejects the overflow, or check_facets the inf
  EXPECT_TRUE(m.find("non-finite") != std::string::npos || m.find("not a valid ASCII STL") != std::string::npos) << m;
  EXPECT_CONTAINS(m, huge.string());
}

// ============================================================================
// Closed-surface validation
// ============================================================================

TEST(SurfaceObstacleValidation, OpenSurface) {
  auto cube = box_surface({0, 0, 0}, {1, 1, 1});
  cube.triangles.erase(cube.triangles.begin() + 4);
  const auto m = message_of([&] { validate_closed_surface(cube); });
  EXPECT_CONTAINS(m, "box: open surface: edge (");
  EXPECT_TRUE(std::regex_search(m, std::regex(R"(edge \([-0-9.,]+\)–\([-0-9.,]+\) belongs to facet \d+ only)"))) << m;
  EXPECT_CONTAINS(message_of([&] { TriangulatedSurfaceObstacle o(cube); }), "open surface");
}

TEST(SurfaceObstacleValidation, NonManifoldEdge) {
  // A fin on the cube edge (0,0,0)–(1,0,0): that edge has three facets.
  Builder b;
  b.s = box_surface({0, 0, 0}, {1, 1, 1});
  for (std::size_t i = 0; i < b.s.points.size(); ++i) b.index[b.s.points[i]] = static_cast<int>(i);
  b.triangle({0, 0, 0}, {1, 0, 0}, {0.5, -1, -1});
  const auto m = message_of([&] { validate_closed_surface(b.s); });
  EXPECT_CONTAINS(m, "non-manifold surface: edge (0,0,0)–(1,0,0) belongs to 3 facets");
  EXPECT_CONTAINS(m, "13)");
}

TEST(SurfaceObstacleValidation, InconsistentOrientation) {
  auto cube = box_surface({0, 0, 0}, {1, 1, 1});
  std::swap(cube.triangles[6][1], cube.triangles[6][2]);
  const auto m = message_of([&] { validate_closed_surface(cube); });
  EXPECT_CONTAINS(m, "inconsistent orientation");
  EXPECT_TRUE(std::regex_search(m, std::regex(R"(facets (7 and \d+|\d+ and 7)$)"))) << m;
}

TEST(SurfaceObstacleValidation, NonManifoldVertex) {
  // Two tetrahedra touching at one vertex (the origin, one shared point).
  Builder b;
  const Point o{0, 0, 0};
  for (double s : {1.0, -1.0}) {
    const std::array<Point, 4> p{o, Point{s, 0, 0}, Point{0, s, 0}, Point{0, 0, s}};
    for (const auto& [i, j, k] : {std::array{0, 1, 2}, std::array{0, 1, 3}, std::array{0, 2, 3}, std::array{1, 2, 3}})
      b.triangle(p[i], p[j], p[k]);
  }
  orient_from_each_tetrahedron(b.s);
  b.s.source = "bow tie";
  ASSERT_GT(enclosed_volume(b.s), 0);
  EXPECT_CONTAINS(message_of([&] { validate_closed_surface(b.s); }), "bow tie: non-manifold vertex (0,0,0)");
}

TEST(SurfaceObstacleValidation, SelfIntersection) {
  // Two closed, interpenetrating tetrahedra in one (binary) file.
  auto a = tetrahedron({0, 0, 0}, 1.0), b = tetrahedron({0.4, 0.3, 0.2}, 1.0);
  for (auto t : b.triangles) {
    for (int& v : t) v += 4;
    a.triangles.push_back(t);
  }
  a.points.insert(a.points.end(), b.points.begin(), b.points.end());
  const auto path = scratch("two_tetrahedra.stl");
  write_binary_stl(path, a);
  const auto s = read_stl(path);
  const auto m = message_of([&] { validate_closed_surface(s); });
  EXPECT_CONTAINS(m, path.string() + ": self-intersecting surface");
  EXPECT_TRUE(std::regex_search(m, std::regex(R"(facets [1-4] and [5-8] intersect)"))) << m;
}

TEST(SurfaceObstacleValidation, ZeroVolumeAndBadIndices) {
  TriangulatedSurface sheet{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}}, {{0, 1, 2}, {0, 2, 1}}, "sheet"};
  EXPECT_CONTAINS(message_of([&] { validate_closed_surface(sheet); }), "sheet: the surface encloses zero volume");
  sheet.triangles[1][2] = 7;
  EXPECT_CONTAINS(message_of([&] { validate_closed_surface(sheet); }), "facet 2 refers to vertex 7 of 3");
  EXPECT_CONTAINS(message_of([&] { validate_closed_surface(TriangulatedSurface{}); }), "no facets");
}

TEST(SurfaceObstacleValidation, DisjointAndNestedComponents) {
  // Two disjoint boxes: fine. A box with a hollow: fine if the inner box is
  // inward oriented, rejected if both face out.
  auto two = box_surface({0, 0, 0}, {1, 1, 1});
  const auto far = box_surface({3, 0, 0}, {4, 1, 1});
  auto append = [](TriangulatedSurface& s, const TriangulatedSurface& t) {
    const int n = static_cast<int>(s.points.size());
    s.points.insert(s.points.end(), t.points.begin(), t.points.end());
    for (auto tri : t.triangles) s.triangles.push_back({tri[0] + n, tri[1] + n, tri[2] + n});
  };
  append(two, far);
  const TriangulatedSurfaceObstacle pair(two);
  EXPECT_NEAR(pair.distance({2, 0.5, 0.5}), 1.0, 1e-14);
  EXPECT_NEAR(pair.distance({3.5, 0.5, 0.5}), -0.5, 1e-14);

  auto hollow = box_surface({0, 0, 0}, {4, 4, 4});
  append(hollow, box_surface({1, 1, 1}, {3, 3, 3}, false));
  const TriangulatedSurfaceObstacle shell(hollow);
  EXPECT_NEAR(shell.distance({2, 2, 2}), 1.0, 1e-14) << "the cavity is outside the obstacle";
  EXPECT_NEAR(shell.distance({0.5, 2, 2}), -0.5, 1e-14);
  auto wrong = box_surface({0, 0, 0}, {4, 4, 4});
  append(wrong, box_surface({1, 1, 1}, {3, 3, 3}, true));
  EXPECT_CONTAINS(message_of([&] { validate_closed_surface(wrong); }), "not oriented consistently");
}

}  // namespace
}  // namespace cmg::contact
