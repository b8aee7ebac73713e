#include "grid/mesh_geometry.hh"

#include <algorithm>
#include <array>
#include <cmath>
#include <numeric>
#include <sstream>
#include <stdexcept>
#include <string>

#include "grid/reference_element.hh"
#include "grid/topology.hh"

namespace cmg::grid {

namespace {

// J_ij = sum_k x_k,i dN_k/dxi_j at xi, determinant in dimension d.
double jacobian_determinant(const Mesh& mesh, int c, const Point& xi) {
  const Shape s = shape_of(mesh.cell_type);
  const int n = shape_nodes(s), d = shape_dimension(s);
  double dN[24];
  shape_gradients(s, xi, dN);
  double J[3][3] = {};
  for (int k = 0; k < n; ++k) {
    const Point& x = mesh.nodes[mesh.cell_node(c, k)];
    for (int i = 0; i < d; ++i)
      for (int j = 0; j < d; ++j) J[i][j] += x[i] * dN[k * d + j];
  }
  if (d == 2) return J[0][0] * J[1][1] - J[0][1] * J[1][0];
  return J[0][0] * (J[1][1] * J[2][2] - J[1][2] * J[2][1]) - J[0][1] * (J[1][0] * J[2][2] - J[1][2] * J[2][0]) +
         J[0][2] * (J[1][0] * J[2][1] - J[1][1] * J[2][0]);
}

double squared_distance(const Point& a, const Point& b) {
  return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]);
}

std::string number(double x) {
  std::ostringstream os;
  os.precision(3);
  os << x;
  return os.str();
}

std::string coordinates(const Point& x) {
  std::ostringstream os;
  os.precision(17);
  os << "(" << x[0] << ", " << x[1] << ", " << x[2] << ")";
  return os.str();
}

std::string describe_cell(const Mesh& mesh, int c) {
  std::string s;
  for (int k = 0; k < nodes_per_cell(mesh.cell_type); ++k) {
    const int v = mesh.cell_node(c, k);
    s += (k ? ", " : "") + node_label(mesh, v) + " " + coordinates(mesh.nodes[v]);
  }
  return s;
}

[[noreturn]] void fail(const Mesh& mesh, const std::string& what) {
  throw std::runtime_error("mesh '" + mesh.source + "': " + what);
}

}  // namespace

std::vector<int> node_components(const Mesh& mesh) {
  std::vector<int> parent(mesh.n_nodes());
  std::iota(parent.begin(), parent.end(), 0);
  auto root = [&](int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  };
  const int npc = nodes_per_cell(mesh.cell_type);
  std::vector<char> used(mesh.n_nodes(), 0);
  for (int c = 0; c < mesh.n_cells(); ++c)
    for (int k = 0; k < npc; ++k) {
      used[mesh.cell_node(c, k)] = 1;
      const int a = root(mesh.cell_node(c, 0)), b = root(mesh.cell_node(c, k));
      if (a != b) parent[std::max(a, b)] = std::min(a, b);
    }
  std::vector<int> comp(mesh.n_nodes(), -1);
  for (int v = 0; v < mesh.n_nodes(); ++v)
    if (used[v]) comp[v] = root(v);
  return comp;
}

void corner_jacobian_determinants(const Mesh& mesh, int c, double* det) {
  const Shape s = shape_of(mesh.cell_type);
  for (int k = 0; k < shape_nodes(s); ++k) det[k] = jacobian_determinant(mesh, c, reference_node(s, k));
}

double cell_volume(const Mesh& mesh, int c) {
  const Shape s = shape_of(mesh.cell_type);
  // det J is constant on simplices and of degree <= 2 per variable on hex8.
  const QuadratureRule& q = quadrature_rule(s, (s == Shape::tri3 || s == Shape::tet4) ? 0 : 2);
  double v = 0.0;
  for (size_t i = 0; i < q.points.size(); ++i) v += q.weights[i] * jacobian_determinant(mesh, c, q.points[i]);
  return v;
}

double shortest_cell_edge(const Mesh& mesh) {
  double h2 = INFINITY;
  for (int c = 0; c < mesh.n_cells(); ++c)
    for (int e = 0; e < n_cell_edges(mesh.cell_type); ++e) {
      const auto ed = cell_edge(mesh.cell_type, e);
      const Point& a = mesh.nodes[mesh.cell_node(c, ed[0])];
      const Point& b = mesh.nodes[mesh.cell_node(c, ed[1])];
      h2 = std::min(h2, (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
    }
  return mesh.n_cells() ? std::sqrt(h2) : 0.0;
}

double coincidence_tolerance(const Mesh& mesh) { return 1e-8 * shortest_cell_edge(mesh); }

std::vector<std::pair<int, int>> find_coincident_nodes(const Mesh& mesh, double tolerance) {
  std::vector<std::pair<int, int>> out;
  const int n = mesh.n_nodes();
  if (n < 2 || !(tolerance > 0.0) || !std::isfinite(tolerance)) return out;
  double extent = 0.0;
  for (const Point& x : mesh.nodes)
    for (double c : x) extent = std::max(extent, std::abs(c));
  if (!std::isfinite(extent)) return out;  // validate_mesh names the node
  // Below round-off of the coordinates a cell index would overflow.
  tolerance = std::max(tolerance, 1e-15 * extent);
  // Integer cells of width `tolerance`: two points within the tolerance lie
  // in the same or in neighbouring cells. Sorted lexicographically, the
  // points of a cell are one range, found by binary search.
  using Key = std::array<long long, 3>;
  std::vector<Key> key(n);
  for (int v = 0; v < n; ++v)
    for (int j = 0; j < 3; ++j) key[v][j] = static_cast<long long>(std::floor(mesh.nodes[v][j] / tolerance));
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return key[a] != key[b] ? key[a] < key[b] : a < b; });
  std::vector<Key> sorted(n);
  for (int i = 0; i < n; ++i) sorted[i] = key[order[i]];
  const int dz = mesh.dim == 3 ? 1 : 0;
  const double tol2 = tolerance * tolerance;
  for (int v = 0; v < n; ++v)
    for (long long i = -1; i <= 1; ++i)
      for (long long j = -1; j <= 1; ++j)
        for (long long k = -dz; k <= dz; ++k) {
          const Key q{key[v][0] + i, key[v][1] + j, key[v][2] + k};
          auto [lo, hi] = std::equal_range(sorted.begin(), sorted.end(), q);
          for (auto it = lo; it != hi; ++it) {
            const int w = order[size_t(it - sorted.begin())];
            if (w <= v) continue;
            const Point &a = mesh.nodes[v], &b = mesh.nodes[w];
            const double d2 =
                (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]);
            if (d2 <= tol2) out.push_back({v, w});
          }
        }
  std::sort(out.begin(), out.end());
  return out;
}

double typical_cell_size(const Mesh& mesh) {
  if (mesh.n_cells() == 0) return 0.0;
  double sum = 0.0;
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const Point& a = mesh.nodes[mesh.cell_node(c, 0)];
    const Point& b = mesh.nodes[mesh.cell_node(c, 1)];
    sum += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
  }
  return sum / mesh.n_cells();
}

bool orient_cells_counterclockwise(Mesh& mesh) {
  if (mesh.dim != 2 || mesh.n_cells() == 0) return false;
  for (int c = 0; c < mesh.n_cells(); ++c)
    if (jacobian_determinant(mesh, c, reference_node(shape_of(mesh.cell_type), 0)) >= 0.0) return false;
  const int npc = nodes_per_cell(mesh.cell_type);
  // tri (0,1,2) -> (0,2,1); quad (0,1,2,3) -> (0,3,2,1): keep node 0, reverse the rest.
  for (int c = 0; c < mesh.n_cells(); ++c) {
    int* v = mesh.cells.data() + size_t(c) * npc;
    for (int i = 1, j = npc - 1; i < j; ++i, --j) std::swap(v[i], v[j]);
  }
  return true;
}

void validate_mesh(const Mesh& mesh) {
  if (mesh.dim != cell_dimension(mesh.cell_type))
    fail(mesh, "dimension " + std::to_string(mesh.dim) + " does not match cell type " + name(mesh.cell_type));
  const int npc = nodes_per_cell(mesh.cell_type), npf = nodes_per_facet(facet_type(mesh.cell_type));
  if (mesh.cells.size() % npc != 0) fail(mesh, "cell array size is not a multiple of " + std::to_string(npc));
  if (mesh.facets.size() % npf != 0) fail(mesh, "facet array size is not a multiple of " + std::to_string(npf));
  if (int(mesh.cell_material.size()) != mesh.n_cells())
    fail(mesh, "cell_material size differs from the number of cells");
  if (int(mesh.facet_tag.size()) != mesh.n_facets()) fail(mesh, "facet_tag size differs from the number of facets");
  if (!mesh.facet_entity.empty() && int(mesh.facet_entity.size()) != mesh.n_facets())
    fail(mesh, "facet_entity is neither empty nor of the number of facets");
  for (int v : mesh.cells)
    if (v < 0 || v >= mesh.n_nodes()) fail(mesh, "cell node index " + std::to_string(v) + " out of range");
  for (int v : mesh.facets)
    if (v < 0 || v >= mesh.n_nodes()) fail(mesh, "facet node index " + std::to_string(v) + " out of range");
  if (!mesh.node_file_tag.empty() && int(mesh.node_file_tag.size()) != mesh.n_nodes())
    fail(mesh, "node_file_tag is neither empty nor of the number of nodes");
  if (!mesh.cell_file_tag.empty() && int(mesh.cell_file_tag.size()) != mesh.n_cells())
    fail(mesh, "cell_file_tag is neither empty nor of the number of cells");
  if (!mesh.facet_file_tag.empty() && int(mesh.facet_file_tag.size()) != mesh.n_facets())
    fail(mesh, "facet_file_tag is neither empty nor of the number of facets");
  // Before any geometry: a NaN coordinate would otherwise surface as an
  // "inverted" cell (every comparison with NaN fails).
  for (int v = 0; v < mesh.n_nodes(); ++v)
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(mesh.nodes[v][j]))
        fail(mesh, node_label(mesh, v) + " has a non-finite coordinate " + coordinates(mesh.nodes[v]));

  const double h = typical_cell_size(mesh);
  const double tol = 1e-12 * std::pow(h, mesh.dim);
  double det[8];
  for (int c = 0; c < mesh.n_cells(); ++c) {
    corner_jacobian_determinants(mesh, c, det);
    for (int k = 0; k < npc; ++k) {
      if (det[k] > tol) continue;
      std::ostringstream os;
      os << cell_label(mesh, c) << " is " << (std::abs(det[k]) <= tol ? "degenerate" : "inverted")
         << " (det J = " << det[k] << " at corner " << k << ", tolerance " << tol << "); " << describe_cell(mesh, c);
      if (mesh.dim == 2 && det[k] < 0) os << " (2D cells of mixed orientation)";
      fail(mesh, os.str());
    }
  }

  // Two copies of a node inside one connected body: the cells on either side
  // use different copies, so the body is cut open there (a slit) and the
  // solution silently changes. Copies in different components are two
  // bodies touching (e.g. the two sides of a mortar interface).
  const std::vector<std::pair<int, int>> coincident = find_coincident_nodes(mesh, coincidence_tolerance(mesh));
  if (coincident.empty()) return;
  const std::vector<int> comp = node_components(mesh);
  for (auto [a, b] : coincident)
    if (comp[a] >= 0 && comp[a] == comp[b])
      fail(mesh, node_label(mesh, a) + " and " + node_label(mesh, b) + " coincide at " + coordinates(mesh.nodes[a]) +
                     " (distance " + number(std::sqrt(squared_distance(mesh.nodes[a], mesh.nodes[b]))) +
                     ") but are distinct nodes of one connected body: cells on either side use different copies, "
                     "which cuts a slit into the body (merge the duplicate nodes, e.g. with gmsh's Coherence)");
}

}  // namespace cmg::grid
