// Helpers shared by test_contact_surface_obstacle.cc and test_contact_level_set_grid.cc: vector
// arithmetic on grid::Point, exception messages, per-process scratch directories, a box surface.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>  // getpid

#include <array>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <string>
#include <system_error>
#include <utility>

#include "contact/surface_obstacle.hh"
#include "grid/mesh.hh"

namespace cmg::contact::test {

using grid::Point;

// --- small vector helpers ---------------------------------------------------
inline Point sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline Point add(const Point& a, const Point& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
inline Point scaled(const Point& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
inline double dot(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline Point cross(const Point& a, const Point& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const Point& a) { return std::sqrt(dot(a, a)); }
inline Point unit(const Point& a) { return scaled(a, 1.0 / norm(a)); }

inline Point random_direction(std::mt19937& rng) {
  std::normal_distribution<double> n;
  return unit(Point{n(rng), n(rng), n(rng)});
}

// --- exceptions and files ----------------------------------------------------

// The message of the exception f() throws (a test failure if none).
template <class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception thrown";
  return {};
}
#define EXPECT_CONTAINS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "message: " << (text)

// A per-process scratch directory <temp>/<prefix>_<pid>, removed at exit.
// Each test executable uses its own prefix (ctest runs them in parallel).
struct ScratchDir {
  std::filesystem::path path;
  explicit ScratchDir(const std::string& prefix)
      : path(std::filesystem::temp_directory_path() / (prefix + "_" + std::to_string(getpid()))) {
    std::filesystem::create_directories(path);
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
};

inline void write_text(const std::filesystem::path& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// --- surfaces ------------------------------------------------------------------

// Adds triangles by their corner coordinates, sharing equal points.
struct Builder {
  TriangulatedSurface s;
  std::map<Point, int> index;
  int point(const Point& p) {
    const auto [it, fresh] = index.emplace(p, static_cast<int>(s.points.size()));
    if (fresh) s.points.push_back(p);
    return it->second;
  }
  void triangle(const Point& a, const Point& b, const Point& c) {
    s.triangles.push_back({point(a), point(b), point(c)});
  }
  void quad(const Point& a, const Point& b, const Point& c, const Point& d) {
    triangle(a, b, c);
    triangle(a, c, d);
  }
};

// The box [lo, hi] as 12 triangles, outward (or inward) oriented.
inline TriangulatedSurface box_surface(const Point& lo, const Point& hi, bool outward = true) {
  Builder b;
  auto c = [&](int i, int j, int k) { return Point{i ? hi[0] : lo[0], j ? hi[1] : lo[1], k ? hi[2] : lo[2]}; };
  b.quad(c(0, 0, 0), c(0, 0, 1), c(0, 1, 1), c(0, 1, 0));
  b.quad(c(1, 0, 0), c(1, 1, 0), c(1, 1, 1), c(1, 0, 1));
  b.quad(c(0, 0, 0), c(1, 0, 0), c(1, 0, 1), c(0, 0, 1));
  b.quad(c(0, 1, 0), c(0, 1, 1), c(1, 1, 1), c(1, 1, 0));
  b.quad(c(0, 0, 0), c(0, 1, 0), c(1, 1, 0), c(1, 0, 0));
  b.quad(c(0, 0, 1), c(1, 0, 1), c(1, 1, 1), c(0, 1, 1));
  if (!outward)
    for (auto& t : b.s.triangles) std::swap(t[1], t[2]);
  b.s.source = outward ? "box" : "inward box";
  return b.s;
}

}  // namespace cmg::contact::test
