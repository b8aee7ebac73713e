#include "contact/surface_obstacle.hh"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/IO/STL.h>
#include <CGAL/Polygon_mesh_processing/orientation.h>
#include <CGAL/Polygon_mesh_processing/self_intersections.h>
#include <CGAL/Surface_mesh.h>
#include <fmt/format.h>

#include <algorithm>
#include <boost/iterator/function_output_iterator.hpp>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <utility>

#include "grid/gmsh_reader.hh"

namespace cmg::contact {
namespace {

using grid::Point;
using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point3 = K::Point_3;
using Triangle3 = K::Triangle_3;
using Mesh = CGAL::Surface_mesh<Point3>;
using TriangleIterator = std::vector<Triangle3>::const_iterator;
using Primitive = CGAL::AABB_triangle_primitive<K, TriangleIterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

Point sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Point add(const Point& a, const Point& b) { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
Point scaled(const Point& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
double dot(const Point& a, const Point& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Point cross(const Point& a, const Point& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double norm(const Point& a) { return std::sqrt(dot(a, a)); }
Point unit(const Point& a) {
  const double n = norm(a);
  return n > 0 ? scaled(a, 1.0 / n) : Point{0, 0, 0};
}
Point3 cgal(const Point& p) { return {p[0], p[1], p[2]}; }
std::string str(const Point& p) { return fmt::format("({:g},{:g},{:g})", p[0], p[1], p[2]); }
std::string name(const TriangulatedSurface& s) { return s.source.empty() ? std::string("surface") : s.source; }

[[noreturn]] void fail(const TriangulatedSurface& s, const std::string& what) {
  throw std::runtime_error(name(s) + ": " + what);
}

std::uint64_t edge_key(int a, int b) {
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint64_t(std::uint32_t(b));
}

// Vertex indices in range, coordinates finite, no zero-area facet (exact
// collinearity test, so repeated vertices are caught too).
void check_facets(const TriangulatedSurface& s) {
  if (s.triangles.empty()) fail(s, "the surface has no facets");
  const int n = static_cast<int>(s.points.size());
  for (std::size_t f = 0; f < s.triangles.size(); ++f) {
    const auto& t = s.triangles[f];
    for (int v : t)
      if (v < 0 || v >= n) fail(s, fmt::format("facet {} refers to vertex {} of {}", f + 1, v, n));
    for (int v : t)
      for (double c : s.points[v])
        if (!std::isfinite(c)) fail(s, fmt::format("facet {} has a non-finite vertex {}", f + 1, str(s.points[v])));
    const auto &a = s.points[t[0]], &b = s.points[t[1]], &c = s.points[t[2]];
    if (CGAL::collinear(cgal(a), cgal(b), cgal(c)))
      fail(s, fmt::format("facet {} is degenerate (zero area): vertices {}, {}, {}", f + 1, str(a), str(b), str(c)));
  }
}

// Directed edge a→b → the facet traversing it; call after the edge checks of
// validate_closed_surface (then each directed edge has one facet).
std::unordered_map<std::uint64_t, int> directed_edges(const TriangulatedSurface& s) {
  std::unordered_map<std::uint64_t, int> owner;
  owner.reserve(3 * s.triangles.size());
  for (std::size_t f = 0; f < s.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k)
      owner.emplace(edge_key(s.triangles[f][k], s.triangles[f][(k + 1) % 3]), static_cast<int>(f));
  return owner;
}

// Every undirected edge in exactly two facets, traversed in opposite
// directions. Reports a non-manifold edge before an open one before an
// inconsistently oriented one (a fin on a closed surface is reported as the
// fin, not as its open edges).
void check_edges(const TriangulatedSurface& s) {
  struct HalfEdge {
    std::uint64_t key;  // (min, max)
    int facet;
    bool forward;  // traversed min → max
  };
  std::vector<HalfEdge> h;
  h.reserve(3 * s.triangles.size());
  for (std::size_t f = 0; f < s.triangles.size(); ++f)
    for (int k = 0; k < 3; ++k) {
      const int a = s.triangles[f][k], b = s.triangles[f][(k + 1) % 3];
      h.push_back({edge_key(std::min(a, b), std::max(a, b)), static_cast<int>(f), a < b});
    }
  std::sort(h.begin(), h.end(),
            [](const HalfEdge& x, const HalfEdge& y) { return x.key != y.key ? x.key < y.key : x.facet < y.facet; });
  auto edge = [&](std::uint64_t key) {
    return fmt::format("edge {}–{}", str(s.points[key >> 32]), str(s.points[key & 0xffffffffu]));
  };
  std::string open, inconsistent;
  for (std::size_t i = 0; i < h.size();) {
    std::size_t j = i;
    while (j < h.size() && h[j].key == h[i].key) ++j;
    if (j - i > 2) {
      std::string facets;
      for (std::size_t k = i; k < j; ++k) facets += fmt::format("{}{}", k > i ? ", " : "", h[k].facet + 1);
      fail(s, fmt::format("non-manifold surface: {} belongs to {} facets ({})", edge(h[i].key), j - i, facets));
    }
    if (j - i == 1 && open.empty())
      open = fmt::format("open surface: {} belongs to facet {} only", edge(h[i].key), h[i].facet + 1);
    if (j - i == 2 && h[i].forward == h[i + 1].forward && inconsistent.empty())
      inconsistent = fmt::format("inconsistent orientation: {} is traversed in the same direction by facets {} and {}",
                                 edge(h[i].key), h[i].facet + 1, h[i + 1].facet + 1);
    i = j;
  }
  if (!open.empty()) fail(s, open);
  if (!inconsistent.empty()) fail(s, inconsistent);
}

// The facets around each vertex form one cycle (no two cones touching at a
// vertex). Walks the fan through the directed-edge map: the facet (v, a, b)
// is followed by the facet traversing v → b.
void check_vertices(const TriangulatedSurface& s) {
  const auto owner = directed_edges(s);
  const std::size_t n = s.points.size();
  std::vector<int> count(n, 0), first(n, -1);
  for (std::size_t f = 0; f < s.triangles.size(); ++f)
    for (int v : s.triangles[f]) {
      ++count[v];
      if (first[v] < 0) first[v] = static_cast<int>(f);
    }
  for (std::size_t v = 0; v < n; ++v) {
    if (first[v] < 0) continue;
    int f = first[v], steps = 0;
    do {
      const auto& t = s.triangles[f];
      const int k = t[0] == int(v) ? 0 : t[1] == int(v) ? 1 : 2;
      f = owner.at(edge_key(int(v), t[(k + 2) % 3]));
      ++steps;
    } while (f != first[v] && steps <= count[v]);
    if (steps != count[v])
      fail(s, fmt::format("non-manifold vertex {}: its {} facets form more than one fan (the fan of facet {} has {})",
                          str(s.points[v]), count[v], first[v] + 1, steps));
  }
}

// Builds a Surface_mesh whose face i is triangle i (reversed if `flip`).
Mesh to_mesh(const TriangulatedSurface& s, bool flip) {
  Mesh m;
  m.reserve(s.points.size(), 3 * s.triangles.size() / 2, s.triangles.size());
  for (const auto& p : s.points) m.add_vertex(cgal(p));
  for (std::size_t f = 0; f < s.triangles.size(); ++f) {
    const auto& t = s.triangles[f];
    const Mesh::Vertex_index a(t[0]), b(flip ? t[2] : t[1]), c(flip ? t[1] : t[2]);
    if (m.add_face(a, b, c) == Mesh::null_face())
      fail(s, fmt::format("facet {} cannot be added to a manifold surface", f + 1));
  }
  return m;
}

void check_self_intersections(const TriangulatedSurface& s, const Mesh& m) {
  // The first intersecting pair ends the search (as PMP::does_self_intersect).
  struct Found {
    int f, g;
  };
  try {
    CGAL::Polygon_mesh_processing::self_intersections(
        m, boost::make_function_output_iterator([](const std::pair<Mesh::Face_index, Mesh::Face_index>& p) {
          throw Found{int(p.first.idx()), int(p.second.idx())};
        }));
  } catch (const Found& e) {
    fail(s, fmt::format("self-intersecting surface: facets {} and {} intersect", std::min(e.f, e.g) + 1,
                        std::max(e.f, e.g) + 1));
  }
}

double bbox_diagonal(const TriangulatedSurface& s) {
  Point lo = s.points.at(0), hi = lo;
  for (const auto& p : s.points)
    for (int j = 0; j < 3; ++j) lo[j] = std::min(lo[j], p[j]), hi[j] = std::max(hi[j], p[j]);
  return norm(sub(hi, lo));
}

bool is_text(const std::string& data) {
  return std::all_of(data.begin(), data.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return (u >= 0x20 && u < 0x7f) || u == '\t' || u == '\n' || u == '\r' || u == '\f' || u == '\v';
  });
}

}  // namespace

TriangulatedSurface read_stl(const std::string& path) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw std::runtime_error(path + ": cannot open STL file: " + std::strerror(errno));
  std::string data((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
  if (file.bad()) throw std::runtime_error(path + ": cannot read STL file");
  const auto begin = data.find_first_not_of(" \t\r\n\f\v");
  if (begin == std::string::npos) throw std::runtime_error(path + ": not an STL file: the file is empty");

  // Route the file to one parser ourselves: CGAL's reader falls back from one
  // format to the other, and its binary parser puts every float it reads,
  // NaNs included, as a key into a std::map (which needs an order).
  std::uint32_t n_binary = 0;
  if (data.size() >= 84) std::memcpy(&n_binary, data.data() + 80, 4);  // little-endian hosts only
  const bool binary = data.size() >= 84 && data.size() == 84 + 50 * std::uint64_t(n_binary);
  if (binary) {
    for (std::uint32_t f = 0; f < n_binary; ++f)
      for (int j = 0; j < 9; ++j) {
        float x;
        std::memcpy(&x, data.data() + 84 + 50 * std::size_t(f) + 12 + 4 * j, 4);
        if (!std::isfinite(x))
          throw std::runtime_error(fmt::format("{}: facet {} has a non-finite vertex coordinate", path, f + 1));
      }
  } else if (data.compare(begin, 5, "solid") != 0 || !is_text(data)) {
    throw std::runtime_error(path +
                             ": not an STL file: neither ASCII (7-bit text starting with 'solid') nor binary "
                             "(84 + 50 N bytes for N facets)");
  }
  // The 80-byte header of a binary file is free text; one starting with
  // "solid" would send CGAL's reader to its ASCII parser first.
  if (binary) std::fill_n(data.begin(), 80, '\0');
  std::istringstream in(std::move(data), std::ios::binary);
  CGAL::IO::set_mode(in, binary ? CGAL::IO::BINARY : CGAL::IO::ASCII);
  std::vector<Point3> points;
  std::vector<std::array<int, 3>> triangles;
  // ASCII: CGAL's ASCII parser itself, as read_STL on a failed ASCII parse
  // would retry the text as binary (and call a short text file empty).
  const bool ok =
      binary ? CGAL::IO::read_STL(in, points, triangles) : CGAL::IO::internal::parse_ASCII_STL(in, points, triangles);
  if (!ok)
    throw std::runtime_error(
        fmt::format("{}: not a valid {} STL file (CGAL::IO::read_STL failed)", path, binary ? "binary" : "ASCII"));

  TriangulatedSurface s;
  s.source = path;
  s.points.reserve(points.size());
  for (const auto& p : points) s.points.push_back({p.x(), p.y(), p.z()});
  s.triangles = std::move(triangles);
  if (s.triangles.empty()) fail(s, "the STL file has no facets");
  check_facets(s);
  return s;
}

double enclosed_volume(const TriangulatedSurface& s) {
  // Relative to the first point, so that a surface far from the origin loses
  // no digits to cancellation.
  if (s.points.empty()) return 0;
  const Point o = s.points[0];
  double v = 0;
  for (const auto& t : s.triangles)
    v += dot(sub(s.points[t[0]], o), cross(sub(s.points[t[1]], o), sub(s.points[t[2]], o)));
  return v / 6;
}

void validate_closed_surface(const TriangulatedSurface& s) {
  check_facets(s);
  check_edges(s);
  check_vertices(s);
  const double volume = enclosed_volume(s), diagonal = bbox_diagonal(s);
  if (!(std::abs(volume) > 1e-12 * diagonal * diagonal * diagonal))
    fail(s, fmt::format("the surface encloses zero volume ({:g})", volume));
  const Mesh m = to_mesh(s, volume < 0);
  check_self_intersections(s, m);
  if (!CGAL::Polygon_mesh_processing::does_bound_a_volume(m))
    fail(s, "the surface's components are not oriented consistently with their nesting (no bounded volume)");
}

// ---------------------------------------------------------------------------

struct TriangulatedSurfaceObstacle::Impl {
  TriangulatedSurface surface;
  std::vector<Triangle3> triangles;
  std::vector<Point> facet_normal;                // unit
  std::vector<std::array<Point, 3>> edge_normal;  // edge k is opposite corner k: n_f + n_g
  std::vector<Point> vertex_normal;               // Σ angle × n_f over the fan
  double on_surface = 0;                          // |x − c| below this: x is on the surface
  Tree tree;

  explicit Impl(TriangulatedSurface s) : surface(std::move(s)) {
    const auto& p = surface.points;
    const auto& tri = surface.triangles;
    triangles.reserve(tri.size());
    facet_normal.reserve(tri.size());
    vertex_normal.assign(p.size(), Point{0, 0, 0});
    for (const auto& t : tri) {
      triangles.emplace_back(cgal(p[t[0]]), cgal(p[t[1]]), cgal(p[t[2]]));
      const Point n = unit(cross(sub(p[t[1]], p[t[0]]), sub(p[t[2]], p[t[0]])));
      facet_normal.push_back(n);
      for (int k = 0; k < 3; ++k) {
        const Point u = sub(p[t[(k + 1) % 3]], p[t[k]]), v = sub(p[t[(k + 2) % 3]], p[t[k]]);
        const double angle = std::atan2(norm(cross(u, v)), dot(u, v));
        vertex_normal[t[k]] = add(vertex_normal[t[k]], scaled(n, angle));
      }
    }
    const auto owner = directed_edges(surface);
    edge_normal.resize(tri.size());
    for (std::size_t f = 0; f < tri.size(); ++f)
      for (int k = 0; k < 3; ++k) {
        const int g = owner.at(edge_key(tri[f][(k + 2) % 3], tri[f][(k + 1) % 3]));
        edge_normal[f][k] = add(facet_normal[f], facet_normal[g]);
      }
    on_surface = 1e-10 * bbox_diagonal(surface);
    tree.insert(triangles.cbegin(), triangles.cend());
    tree.build();
    tree.accelerate_distance_queries();
  }

  SurfaceQuery query(const Point& x) const {
    SurfaceQuery q;
    if (!(std::isfinite(x[0]) && std::isfinite(x[1]) && std::isfinite(x[2]))) {
      const double nan = std::numeric_limits<double>::quiet_NaN();
      q.distance = nan;
      q.gradient = q.closest = {nan, nan, nan};
      return q;
    }
    const auto [cp, it] = tree.closest_point_and_primitive(cgal(x));
    const int f = static_cast<int>(it - triangles.cbegin());
    const Point c{cp.x(), cp.y(), cp.z()};
    const Point n = pseudonormal(f, c);
    const Point r = sub(x, c);
    const double length = norm(r);
    const double sign = dot(r, n) < 0 ? -1.0 : 1.0;
    q.distance = sign * length;
    q.gradient = length > on_surface ? scaled(r, sign / length) : unit(n);
    q.closest = c;
    q.facet = f;
    return q;
  }

  // The pseudonormal of the feature of facet f holding c: barycentric
  // coordinates below a relative 1e-9 put c on an edge (one) or at a vertex
  // (two). Taking an edge or vertex for a point just inside the facet is
  // harmless (the sign stays right unless the surface folds back onto
  // itself); the reverse would not be, hence the tolerance.
  Point pseudonormal(int f, const Point& c) const {
    const auto& t = surface.triangles[f];
    const Point &a = surface.points[t[0]], &b = surface.points[t[1]], &d = surface.points[t[2]];
    const Point e0 = sub(b, a), e1 = sub(d, a), e2 = sub(c, a);
    const double d00 = dot(e0, e0), d01 = dot(e0, e1), d11 = dot(e1, e1), d20 = dot(e2, e0), d21 = dot(e2, e1);
    const double denominator = d00 * d11 - d01 * d01;
    const double l1 = (d11 * d20 - d01 * d21) / denominator, l2 = (d00 * d21 - d01 * d20) / denominator;
    const std::array<double, 3> l{1 - l1 - l2, l1, l2};
    constexpr double tol = 1e-9;
    const int n_small = (l[0] < tol) + (l[1] < tol) + (l[2] < tol);
    if (n_small == 0) return facet_normal[f];
    if (n_small == 1) {
      const int k = l[0] < tol ? 0 : l[1] < tol ? 1 : 2;
      return edge_normal[f][k];
    }
    const int k = l[0] >= l[1] && l[0] >= l[2] ? 0 : l[1] >= l[2] ? 1 : 2;
    return vertex_normal[t[k]];
  }
};

TriangulatedSurfaceObstacle::TriangulatedSurfaceObstacle(TriangulatedSurface surface) {
  validate_closed_surface(surface);
  if (enclosed_volume(surface) < 0)
    for (auto& t : surface.triangles) std::swap(t[1], t[2]);
  impl_ = std::make_unique<Impl>(std::move(surface));
}
TriangulatedSurfaceObstacle::~TriangulatedSurfaceObstacle() = default;
TriangulatedSurfaceObstacle::TriangulatedSurfaceObstacle(TriangulatedSurfaceObstacle&&) noexcept = default;
TriangulatedSurfaceObstacle& TriangulatedSurfaceObstacle::operator=(TriangulatedSurfaceObstacle&&) noexcept = default;

double TriangulatedSurfaceObstacle::distance(const Point& x) const { return impl_->query(x).distance; }
Point TriangulatedSurfaceObstacle::gradient(const Point& x) const { return impl_->query(x).gradient; }
SurfaceQuery TriangulatedSurfaceObstacle::query(const Point& x) const { return impl_->query(x); }
const TriangulatedSurface& TriangulatedSurfaceObstacle::surface() const { return impl_->surface; }
std::string TriangulatedSurfaceObstacle::describe() const {
  return fmt::format("triangulated surface {} ({} facets)", name(impl_->surface), impl_->surface.triangles.size());
}

std::unique_ptr<Obstacle> make_stl_obstacle(const std::string& path) {
  return std::make_unique<TriangulatedSurfaceObstacle>(read_stl(path));
}

TriangulatedSurface read_surface_mesh(const std::string& path) {
  grid::SurfaceTriangles t = grid::read_surface_triangles(path);
  TriangulatedSurface s;
  s.source = path;
  s.triangles = std::move(t.triangles);
  s.points = std::move(t.points);
  for (std::size_t i = 0; i < s.points.size(); ++i)
    for (double c : s.points[i])
      if (!std::isfinite(c))
        throw std::runtime_error(fmt::format("{}: node {} has a non-finite coordinate", path, t.file_tags[i]));
  return s;
}

std::unique_ptr<Obstacle> make_surface_mesh_obstacle(const std::string& path) {
  return std::make_unique<TriangulatedSurfaceObstacle>(read_surface_mesh(path));
}

}  // namespace cmg::contact
