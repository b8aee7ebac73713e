#include "contact/contact_boundary.hh"

#include <algorithm>
#include <cmath>
#include <set>

#include "contact/boundary_conditions.hh"
#include "grid/topology.hh"

namespace cmg::contact {

BoundaryNodes boundary_nodes(const grid::Mesh& mesh, const std::vector<std::string>& names) {
  std::set<int> tags;
  for (const auto& n : names) tags.insert(boundary_tag(mesh, n));
  const int npf = grid::nodes_per_facet(grid::facet_type(mesh.cell_type));
  const int npc = grid::nodes_per_cell(mesh.cell_type);
  const grid::FacetCells owners = grid::match_facets_to_cells(mesh);

  std::vector<int> index(mesh.n_nodes(), -1);
  BoundaryNodes out;
  for (int f = 0; f < mesh.n_facets(); ++f) {
    if (!tags.count(mesh.facet_tag[f])) continue;
    for (int k = 0; k < npf; ++k) {
      const int p = mesh.facet_node(f, k);
      if (index[p] < 0) {
        index[p] = 0;
        out.nodes.push_back(p);
      }
    }
  }
  std::sort(out.nodes.begin(), out.nodes.end());
  for (std::size_t i = 0; i < out.nodes.size(); ++i) index[out.nodes[i]] = static_cast<int>(i);
  out.area.assign(out.nodes.size(), 0.0);
  out.outer_normal.assign(out.nodes.size(), grid::Point{0, 0, 0});

  for (int f = 0; f < mesh.n_facets(); ++f) {
    if (!tags.count(mesh.facet_tag[f])) continue;
    const auto& a = mesh.nodes[mesh.facet_node(f, 0)];
    const auto& b = mesh.nodes[mesh.facet_node(f, 1)];
    grid::Point n{0, 0, 0};  // |n| = facet area (length in 2D)
    if (npf == 2) {
      n = {b[1] - a[1], -(b[0] - a[0]), 0.0};
    } else {
      const auto& c = mesh.nodes[mesh.facet_node(f, 2)];
      grid::Point u, v;
      if (npf == 3) {
        u = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
        v = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
      } else {
        const auto& d = mesh.nodes[mesh.facet_node(f, 3)];
        u = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
        v = {d[0] - b[0], d[1] - b[1], d[2] - b[2]};
      }
      // Half the cross product: of two edges for a triangle, of the two
      // diagonals for a quadrilateral (exact for planar quads).
      n = {0.5 * (u[1] * v[2] - u[2] * v[1]), 0.5 * (u[2] * v[0] - u[0] * v[2]), 0.5 * (u[0] * v[1] - u[1] * v[0])};
    }
    const double area = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    // Orient outwards: away from the centroid of the cell the facet bounds.
    grid::Point fc{0, 0, 0}, cc{0, 0, 0};
    for (int k = 0; k < npf; ++k)
      for (int j = 0; j < 3; ++j) fc[j] += mesh.nodes[mesh.facet_node(f, k)][j] / npf;
    const int cell = owners.cell[f];
    for (int k = 0; k < npc; ++k)
      for (int j = 0; j < 3; ++j) cc[j] += mesh.nodes[mesh.cell_node(cell, k)][j] / npc;
    const double side = (fc[0] - cc[0]) * n[0] + (fc[1] - cc[1]) * n[1] + (fc[2] - cc[2]) * n[2];
    const double sign = side < 0 ? -1.0 : 1.0;
    for (int k = 0; k < npf; ++k) {
      const int i = index[mesh.facet_node(f, k)];
      out.area[i] += area / npf;
      for (int j = 0; j < 3; ++j) out.outer_normal[i][j] += sign * n[j];
    }
  }
  for (auto& n : out.outer_normal) {
    const double l = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
    if (l > 0)
      for (double& v : n) v /= l;
  }
  return out;
}

}  // namespace cmg::contact
