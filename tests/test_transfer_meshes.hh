// Meshes for the transfer/ tests, built in code: structured blocks
// [lo, hi] of n₀×n₁(×n₂) cells (quad4 / tri3 in 2D, hex8 / tet4 in 3D —
// tets by Kuhn's subdivision, conforming), whose nodes can be mapped by a
// function (to bend the block into a cylinder sector, or to distort the
// cells while keeping the sides flat). Boundary facets carry the tags
// xmin=1, xmax=2, ymin=3, ymax=4, zmin=5, zmax=6 with those names (sides of
// the *unmapped* block), so "ymax" of a 2D block or "zmax" of a 3D block is
// its top. Also hand-built flat surfaces for the timing test.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <numeric>

#include "grid/mesh.hh"
#include "grid/topology.hh"
#include "transfer/surface.hh"

namespace cmg::transfer::test {

using MapFn = std::function<grid::Point(const grid::Point&)>;

inline grid::Mesh block_mesh(grid::CellType type, std::array<int, 3> n, grid::Point lo, grid::Point hi,
                             const MapFn& map = nullptr) {
  using grid::CellType;
  grid::Mesh m;
  m.cell_type = type;
  m.dim = grid::cell_dimension(type);
  m.source = "block mesh";
  const int d = m.dim;
  if (d == 2) n[2] = 0;
  const int n0 = n[0] + 1, n1 = n[1] + 1, n2 = d == 3 ? n[2] + 1 : 1;
  auto id = [&](int i, int j, int k) { return i + n0 * (j + n1 * k); };
  std::vector<std::array<int, 3>> ijk;
  for (int k = 0; k < n2; ++k)
    for (int j = 0; j < n1; ++j)
      for (int i = 0; i < n0; ++i) {
        grid::Point p{lo[0] + (hi[0] - lo[0]) * i / n[0], lo[1] + (hi[1] - lo[1]) * j / n[1],
                      d == 3 ? lo[2] + (hi[2] - lo[2]) * k / n[2] : 0.0};
        m.nodes.push_back(map ? map(p) : p);
        ijk.push_back({i, j, k});
      }
  auto det = [&](const int* c, int nn) {
    const auto &a = m.nodes[c[0]], &b = m.nodes[c[1]], &e = m.nodes[c[2]];
    if (nn == 3) return (b[0] - a[0]) * (e[1] - a[1]) - (b[1] - a[1]) * (e[0] - a[0]);
    const auto& f = m.nodes[c[3]];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
    const double v[3] = {e[0] - a[0], e[1] - a[1], e[2] - a[2]};
    const double w[3] = {f[0] - a[0], f[1] - a[1], f[2] - a[2]};
    return u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) + u[2] * (v[0] * w[1] - v[1] * w[0]);
  };
  for (int k = 0; k < (d == 3 ? n[2] : 1); ++k)
    for (int j = 0; j < n[1]; ++j)
      for (int i = 0; i < n[0]; ++i) {
        const int v0 = id(i, j, k), v1 = id(i + 1, j, k), v2 = id(i + 1, j + 1, k), v3 = id(i, j + 1, k);
        if (type == CellType::quad4) {
          m.cells.insert(m.cells.end(), {v0, v1, v2, v3});
        } else if (type == CellType::tri3) {
          int a[3] = {v0, v1, v2}, b[3] = {v0, v2, v3};
          if (det(a, 3) < 0) std::swap(a[1], a[2]);
          if (det(b, 3) < 0) std::swap(b[1], b[2]);
          m.cells.insert(m.cells.end(), a, a + 3);
          m.cells.insert(m.cells.end(), b, b + 3);
        } else if (type == CellType::hex8) {
          m.cells.insert(m.cells.end(), {v0, v1, v2, v3, id(i, j, k + 1), id(i + 1, j, k + 1), id(i + 1, j + 1, k + 1),
                                         id(i, j + 1, k + 1)});
        } else {
          int axes[3] = {0, 1, 2};
          do {  // Kuhn: one tet per axis order along (0,0,0) -> (1,1,1)
            int c[4], off[3] = {0, 0, 0};
            c[0] = id(i, j, k);
            for (int s = 0; s < 3; ++s) {
              off[axes[s]] = 1;
              c[s + 1] = id(i + off[0], j + off[1], k + off[2]);
            }
            if (det(c, 4) < 0) std::swap(c[1], c[2]);
            m.cells.insert(m.cells.end(), c, c + 4);
          } while (std::next_permutation(axes, axes + 3));
        }
      }
  m.cell_material.assign(m.n_cells(), 1);
  m.material_names["body"] = 1;
  const char* names[6] = {"xmin", "xmax", "ymin", "ymax", "zmin", "zmax"};
  for (int t = 0; t < 2 * d; ++t) m.boundary_names[names[t]] = t + 1;
  const int npc = grid::nodes_per_cell(type), npf = grid::nodes_per_facet(grid::facet_type(type));
  for (int c = 0; c < m.n_cells(); ++c)
    for (int f = 0; f < grid::n_cell_facets(type); ++f) {
      int local[4];
      grid::cell_facet(type, f, local);
      for (int axis = 0; axis < d; ++axis)
        for (int side = 0; side < 2; ++side) {
          const int target = side == 0 ? 0 : n[axis];
          bool on = true;
          for (int k = 0; k < npf && on; ++k) on = ijk[m.cells[c * npc + local[k]]][axis] == target;
          if (!on) continue;
          for (int k = 0; k < npf; ++k) m.facets.push_back(m.cells[c * npc + local[k]]);
          m.facet_tag.push_back(2 * axis + side + 1);
        }
    }
  return m;
}

/// (r, θ, z) -> (r cos θ, r sin θ, z): a block in (r, θ) becomes a sector.
inline grid::Point cylinder_map(const grid::Point& p) { return {p[0] * std::cos(p[1]), p[0] * std::sin(p[1]), p[2]}; }

/// Rigid rotation about the z axis by `angle` (then about x by `tilt`), then shift.
inline MapFn rigid_map(double angle, double tilt, grid::Point shift, MapFn inner = nullptr) {
  return [=](const grid::Point& q) {
    const grid::Point p = inner ? inner(q) : q;
    const double c = std::cos(angle), s = std::sin(angle), ct = std::cos(tilt), st = std::sin(tilt);
    const double x = c * p[0] - s * p[1], y = s * p[0] + c * p[1], z = p[2];
    return grid::Point{x + shift[0], ct * y - st * z + shift[1], st * y + ct * z + shift[2]};
  };
}

/// Smooth in-plane distortion that keeps the planes z = const and x, y = const
/// sides of the unit-ish block in place: cells become non-affine, flat sides stay flat.
inline MapFn distortion(double eps, grid::Point lo, grid::Point hi) {
  return [=](const grid::Point& p) {
    const double u = (p[0] - lo[0]) / (hi[0] - lo[0]), v = (p[1] - lo[1]) / (hi[1] - lo[1]);
    const double s = std::sin(M_PI * u) * std::sin(M_PI * v);
    return grid::Point{p[0] + eps * (hi[0] - lo[0]) * s * std::sin(3.1 * v),
                       p[1] + eps * (hi[1] - lo[1]) * s * std::cos(2.3 * u), p[2]};
  };
}

/// A flat n×n surface of quad4 (or 2n² tri3) faces on [x0,x1]×[y0,y1] at
/// height z, normal +z (up = true) or −z.
inline Surface flat_surface(grid::FacetType type, int nx, int ny, double x0, double x1, double y0, double y1, double z,
                            bool up) {
  Surface s;
  s.dim = 3;
  s.face_type = type;
  s.source = "flat surface";
  auto id = [&](int i, int j) { return i + (nx + 1) * j; };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      s.x.push_back({x0 + (x1 - x0) * i / nx, y0 + (y1 - y0) * j / ny, z});
      s.mesh_node.push_back(id(i, j));
    }
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      int q[4] = {id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)};
      if (!up) std::swap(q[1], q[3]);
      if (type == grid::FacetType::quad4) {
        s.faces.insert(s.faces.end(), q, q + 4);
      } else {
        s.faces.insert(s.faces.end(), {q[0], q[1], q[2], q[0], q[2], q[3]});
      }
    }
  s.mesh_facet.assign(s.n_faces(), -1);
  return s;
}

}  // namespace cmg::transfer::test
