#include "grid/mesh_geometry.hh"

#include <cmath>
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

std::string describe_cell(const Mesh& mesh, int c) {
  std::ostringstream os;
  os.precision(10);
  os << "nodes";
  for (int k = 0; k < nodes_per_cell(mesh.cell_type); ++k) {
    const int v = mesh.cell_node(c, k);
    const Point& x = mesh.nodes[v];
    os << " " << v << " (" << x[0] << ", " << x[1] << ", " << x[2] << ")";
  }
  return os.str();
}

[[noreturn]] void fail(const Mesh& mesh, const std::string& what) {
  throw std::runtime_error("mesh '" + mesh.source + "': " + what);
}

}  // namespace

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

  const double h = typical_cell_size(mesh);
  const double tol = 1e-12 * std::pow(h, mesh.dim);
  double det[8];
  for (int c = 0; c < mesh.n_cells(); ++c) {
    corner_jacobian_determinants(mesh, c, det);
    for (int k = 0; k < npc; ++k) {
      if (det[k] > tol) continue;
      std::ostringstream os;
      os << "cell " << c << " is " << (std::abs(det[k]) <= tol ? "degenerate" : "inverted") << " (det J = " << det[k]
         << " at corner " << k << ", tolerance " << tol << "); " << describe_cell(mesh, c);
      if (mesh.dim == 2 && det[k] < 0) os << " (2D cells of mixed orientation)";
      fail(mesh, os.str());
    }
  }
}

}  // namespace cmg::grid
