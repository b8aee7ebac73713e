#include "transfer/surface.hh"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <set>
#include <stdexcept>
#include <string>

#include "grid/reference_element.hh"
#include "grid/topology.hh"
#include "transfer/detail/face_geometry.hh"

namespace cmg::transfer {

namespace {

std::string source_of(const grid::Mesh& mesh) { return mesh.source.empty() ? std::string("mesh") : mesh.source; }

std::string describe_facet(const grid::Mesh& mesh, int f) {
  const int npf = grid::nodes_per_facet(grid::facet_type(mesh.cell_type));
  std::string t = "facet with nodes";
  double c[3] = {0, 0, 0};
  for (int k = 0; k < npf; ++k) {
    const int p = mesh.facet_node(f, k);
    t += " " + std::to_string(p);
    for (int j = 0; j < 3; ++j) c[j] += mesh.nodes[p][j] / npf;
  }
  char buf[96];
  std::snprintf(buf, sizeof buf, " at (%.6g, %.6g, %.6g)", c[0], c[1], c[2]);
  return t + buf;
}

// A contact surface must be a consistently oriented 2-manifold (with
// boundary) of boundary facets: the averaged normals, the rim of the
// crosspoint modification and the projection all rely on it. Facets come
// oriented outward from their cells, so two facets that share an edge
// must run along it in opposite directions, and no edge may have more than
// two facets; otherwise the tag mixes facets of the two sides of a fold (two
// bodies touching along an edge, say), where the averaged normals cancel.
void check_manifold(const grid::Mesh& mesh, const Surface& s) {
  const int npf = s.nodes_per_face();
  struct Edge {
    int a, b, face;
    bool forward;
  };
  std::vector<Edge> edges;
  for (int f = 0; f < s.n_faces(); ++f)
    for (int k = 0; k < (s.dim == 2 ? 1 : npf); ++k) {
      const int p = s.face_node(f, k), q = s.face_node(f, (k + 1) % npf);
      if (s.dim == 2) {  // line2: its two nodes are its "edges"; one face starts, one ends there
        edges.push_back({p, p, f, true});
        edges.push_back({q, q, f, false});
      } else {
        edges.push_back({std::min(p, q), std::max(p, q), f, p < q});
      }
    }
  std::sort(edges.begin(), edges.end(), [](const Edge& x, const Edge& y) {
    return x.a != y.a ? x.a < y.a : x.b != y.b ? x.b < y.b : x.face < y.face;
  });
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j].a == edges[i].a && edges[j].b == edges[i].b) ++j;
    const bool too_many = j - i > 2;
    const bool same_way = j - i == 2 && edges[i].forward == edges[i + 1].forward;
    if (too_many || same_way) {
      const std::string a = std::to_string(s.mesh_node[edges[i].a]);
      const std::string where = s.dim == 2 ? "node " + a : "edge " + a + "-" + std::to_string(s.mesh_node[edges[i].b]);
      throw std::runtime_error(s.source + ": the " + describe_facet(mesh, s.mesh_facet[edges[i].face]) + " and the " +
                               describe_facet(mesh, s.mesh_facet[edges[i + 1].face]) + " meet at " + where + " " +
                               (too_many ? "with " + std::to_string(j - i) + " facets (not a surface)"
                                         : "with opposite orientations (their outward normals fold onto each other)") +
                               ": a contact surface must be a consistently oriented part of one body's boundary");
    }
    i = j;
  }
}

// `source` names the surface in messages and in Surface::source.
Surface build_surface(const grid::Mesh& mesh, const std::vector<int>& tags, const std::string& source) {
  const std::set<int> wanted(tags.begin(), tags.end());
  Surface s;
  s.dim = mesh.dim;
  s.face_type = grid::facet_type(mesh.cell_type);
  s.source = source;
  const int npf = grid::nodes_per_facet(s.face_type);
  const int npc = grid::nodes_per_cell(mesh.cell_type);

  std::vector<int> facets;
  for (int f = 0; f < mesh.n_facets(); ++f)
    if (wanted.count(mesh.facet_tag[f])) facets.push_back(f);
  if (facets.empty()) {
    std::string t;
    for (int x : tags) t += (t.empty() ? "" : ", ") + std::to_string(x);
    throw std::runtime_error(s.source + ": no boundary facet has tag(s) " + t);
  }
  const grid::FacetCells owners = grid::match_facets_to_cells(mesh);
  for (int f : facets)
    if (owners.n_cells[f] > 1)
      throw std::runtime_error(s.source + ": the " + describe_facet(mesh, f) + " bounds " +
                               std::to_string(owners.n_cells[f]) +
                               " cells: it is inside the mesh, a contact surface must lie on "
                               "the boundary of a body");

  std::vector<int> index(mesh.n_nodes(), -1);
  for (int f : facets)
    for (int k = 0; k < npf; ++k) index[mesh.facet_node(f, k)] = 0;
  for (int p = 0; p < mesh.n_nodes(); ++p)
    if (index[p] == 0) {
      index[p] = static_cast<int>(s.mesh_node.size());
      s.mesh_node.push_back(p);
      s.x.push_back(mesh.nodes[p]);
    }

  for (int f : facets) {
    int v[4];
    for (int k = 0; k < npf; ++k) v[k] = index[mesh.facet_node(f, k)];
    s.faces.insert(s.faces.end(), v, v + npf);
    s.mesh_facet.push_back(f);
    // Outward: the normal must point away from the centroid of the cell.
    const int face = s.n_faces() - 1;
    const FaceGeometry g = FaceGeometry::of(s, face);
    const Vec3 n = g.normal(g.centre());
    Vec3 fc = Vec3::Zero(), cc = Vec3::Zero();
    for (int k = 0; k < npf; ++k) fc += g.X[k] / npf;
    const int cell = owners.cell[f];
    for (int k = 0; k < npc; ++k) {
      const auto& x = mesh.nodes[mesh.cell_node(cell, k)];
      cc += Vec3(x[0], x[1], x[2]) / npc;
    }
    if (n.dot(fc - cc) < 0) {
      int* w = &s.faces[face * npf];
      if (npf == 2) std::swap(w[0], w[1]);
      if (npf == 3) std::swap(w[1], w[2]);
      if (npf == 4) std::swap(w[1], w[3]);  // (0,1,2,3) -> (0,3,2,1)
    }
  }
  check_manifold(mesh, s);
  return s;
}

}  // namespace

Surface make_surface(const grid::Mesh& mesh, const std::vector<std::string>& boundary_names) {
  std::vector<int> tags;
  std::string names;
  for (const auto& n : boundary_names) {
    const auto it = mesh.boundary_names.find(n);
    if (it == mesh.boundary_names.end()) {
      // A name of the wrong dimension is a common slip: say what it is.
      const char* what_it_is = nullptr;
      if (mesh.material_names.count(n)) what_it_is = mesh.dim == 3 ? "a volume" : "a surface (a 2D body)";
      const auto low = mesh.lower_dimensional_names.find(n);
      if (low != mesh.lower_dimensional_names.end()) what_it_is = low->second == 0 ? "a point group" : "a curve";
      if (what_it_is)
        throw std::runtime_error(source_of(mesh) + ": '" + n + "' is " + what_it_is + ", a contact surface must be " +
                                 (mesh.dim == 3 ? "a boundary surface" : "a boundary curve") +
                                 " (a physical group of dimension " + std::to_string(mesh.dim - 1) + ")");
      std::string have;
      for (const auto& [k, v] : mesh.boundary_names) have += (have.empty() ? "" : ", ") + k;
      throw std::runtime_error(source_of(mesh) + ": no boundary named '" + n +
                               "' (the mesh has: " + (have.empty() ? std::string("none") : have) + ")");
    }
    tags.push_back(it->second);
    names += (names.empty() ? "" : ", ") + n;
  }
  return build_surface(mesh, tags, source_of(mesh) + " [" + names + "]");
}

Surface make_surface_by_tags(const grid::Mesh& mesh, const std::vector<int>& tags) {
  return build_surface(mesh, tags, source_of(mesh));
}

void validate_surface(const Surface& s) {
  const std::string where = (s.source.empty() ? std::string("surface") : s.source) + ": ";
  const bool ok_dim =
      (s.dim == 2 && s.face_type == grid::FacetType::line2) || (s.dim == 3 && s.face_type != grid::FacetType::line2);
  if (!ok_dim)
    throw std::invalid_argument(where + "face type " + grid::name(s.face_type) + " does not fit dimension " +
                                std::to_string(s.dim));
  if (s.faces.size() % s.nodes_per_face() != 0)
    throw std::invalid_argument(where + "face array size is no multiple of the nodes per face");
  if (s.n_faces() == 0) throw std::invalid_argument(where + "no faces");
  if (!s.mesh_node.empty() && s.mesh_node.size() != s.x.size())
    throw std::invalid_argument(where + "mesh_node and x differ in size");
  for (int f = 0; f < s.n_faces(); ++f)
    for (int k = 0; k < s.nodes_per_face(); ++k) {
      const int p = s.face_node(f, k);
      if (p < 0 || p >= s.n_nodes())
        throw std::invalid_argument(where + "face " + std::to_string(f) + " has node index " + std::to_string(p) +
                                    " out of range");
    }
}

namespace {

// Order-2 Gauss rule on the face reference element, scaled by the area
// element: calls fn(N, dΓ weight, unit normal).
template <class Fn>
void integrate_face(const FaceGeometry& g, Fn fn) {
  const auto& rule = grid::quadrature_rule(g.shape, 2);
  for (std::size_t q = 0; q < rule.points.size(); ++q) {
    const Vec2 xi(rule.points[q][0], rule.points[q][1]);
    double N[4];
    Vec3 x, t1, t2;
    g.eval(xi, N, x, t1, t2);
    const Vec3 n = g.dim == 2 ? Vec3(t1[1], -t1[0], 0.0) : Vec3(t1.cross(t2));
    const double j = n.norm();
    fn(N, rule.weights[q] * j, Vec3(n / j));
  }
}

}  // namespace

double longest_edge(const Surface& s, int f) {
  const int npf = s.nodes_per_face();
  double h = 0.0;
  for (int a = 0; a < npf; ++a) {
    const grid::Point& x = s.x[s.face_node(f, a)];
    const grid::Point& y = s.x[s.face_node(f, (a + 1) % npf)];
    h = std::max(h, std::hypot(x[0] - y[0], x[1] - y[1], x[2] - y[2]));
  }
  return h;
}

std::vector<double> node_face_sizes(const Surface& s) {
  std::vector<double> h(s.n_nodes(), 0.0);
  for (int f = 0; f < s.n_faces(); ++f) {
    const double e = longest_edge(s, f);
    for (int a = 0; a < s.nodes_per_face(); ++a) h[s.face_node(f, a)] = std::max(h[s.face_node(f, a)], e);
  }
  return h;
}

double face_area(const Surface& s, int f) {
  double a = 0;
  integrate_face(FaceGeometry::of(s, f), [&](const double*, double w, const Vec3&) { a += w; });
  return a;
}

void face_node_areas(const Surface& s, int f, double* out) {
  const int npf = s.nodes_per_face();
  for (int k = 0; k < npf; ++k) out[k] = 0;
  integrate_face(FaceGeometry::of(s, f), [&](const double* N, double w, const Vec3&) {
    for (int k = 0; k < npf; ++k) out[k] += w * N[k];
  });
}

std::vector<double> node_areas(const Surface& s) {
  std::vector<double> area(s.n_nodes(), 0.0);
  const int npf = s.nodes_per_face();
  double a[4];
  for (int f = 0; f < s.n_faces(); ++f) {
    face_node_areas(s, f, a);
    for (int k = 0; k < npf; ++k) area[s.face_node(f, k)] += a[k];
  }
  return area;
}

std::vector<grid::Point> averaged_normals(const Surface& s) {
  std::vector<Vec3> sum(s.n_nodes(), Vec3::Zero());
  const int npf = s.nodes_per_face();
  for (int f = 0; f < s.n_faces(); ++f)
    integrate_face(FaceGeometry::of(s, f), [&](const double* N, double w, const Vec3& n) {
      for (int k = 0; k < npf; ++k) sum[s.face_node(f, k)] += w * N[k] * n;
    });
  std::vector<grid::Point> out(s.n_nodes(), grid::Point{0, 0, 0});
  for (int p = 0; p < s.n_nodes(); ++p) {
    const double l = sum[p].norm();
    if (l > 0) out[p] = {sum[p][0] / l, sum[p][1] / l, sum[p][2] / l};
  }
  return out;
}

std::vector<char> boundary_nodes(const Surface& s) {
  std::vector<char> out(s.n_nodes(), 0);
  const int npf = s.nodes_per_face();
  if (s.dim == 2) {
    std::vector<int> count(s.n_nodes(), 0);
    for (int p : s.faces) ++count[p];
    for (int p = 0; p < s.n_nodes(); ++p) out[p] = count[p] == 1;
    return out;
  }
  std::vector<std::pair<int, int>> edges;
  edges.reserve(s.faces.size());
  for (int f = 0; f < s.n_faces(); ++f)
    for (int k = 0; k < npf; ++k) {
      const int a = s.face_node(f, k), b = s.face_node(f, (k + 1) % npf);
      edges.emplace_back(std::min(a, b), std::max(a, b));
    }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i;
    while (j < edges.size() && edges[j] == edges[i]) ++j;
    if (j - i == 1) out[edges[i].first] = out[edges[i].second] = 1;
    i = j;
  }
  return out;
}

}  // namespace cmg::transfer
