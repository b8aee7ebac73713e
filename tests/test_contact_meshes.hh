// Structured meshes for the contact/ tests, built in code: the unit square
// split into n×n tri3 or quad4 cells, the unit cube into n³ hex8 or 6n³ tet4
// (Kuhn's subdivision, conforming across cubes). Boundary facets carry the
// tags left=1 (x=0), right=2 (x=1), bottom=3 (y=0), top=4 (y=1), front=5
// (z=0), back=6 (z=1) with those names; all cells have material 1 "body".
// Interior nodes can be moved randomly by up to ±perturb/2 cell widths,
// which makes quads/hexes non-affine and patch tests meaningful.
#pragma once

#include <algorithm>
#include <array>
#include <random>

#include "grid/mesh.hh"

namespace cmg::contact::test {

inline grid::Mesh structured_mesh(grid::CellType type, int n, double perturb = 0.0, unsigned seed = 7) {
  using grid::CellType;
  grid::Mesh m;
  m.cell_type = type;
  m.dim = grid::cell_dimension(type);
  m.source = "structured test mesh";
  const int d = m.dim, n1 = n + 1, nz = d == 3 ? n1 : 1;
  const double h = 1.0 / n;
  auto id = [&](int i, int j, int k) { return i + n1 * (j + n1 * k); };
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-0.5, 0.5);
  m.nodes.resize(static_cast<size_t>(n1) * n1 * nz);
  for (int k = 0; k < nz; ++k)
    for (int j = 0; j < n1; ++j)
      for (int i = 0; i < n1; ++i) {
        grid::Point p{i * h, j * h, d == 3 ? k * h : 0.0};
        const bool interior = i > 0 && i < n && j > 0 && j < n && (d == 2 || (k > 0 && k < n));
        if (interior && perturb > 0)
          for (int c = 0; c < d; ++c) p[c] += perturb * h * u(rng);
        m.nodes[id(i, j, k)] = p;
      }

  auto orient = [&](int* c, int nn) {  // positive Jacobian for simplices
    const auto &a = m.nodes[c[0]], &b = m.nodes[c[1]], &e = m.nodes[c[2]];
    double det;
    if (nn == 3) {
      det = (b[0] - a[0]) * (e[1] - a[1]) - (b[1] - a[1]) * (e[0] - a[0]);
    } else {
      const auto& f = m.nodes[c[3]];
      const double u0[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double v0[3] = {e[0] - a[0], e[1] - a[1], e[2] - a[2]};
      const double w0[3] = {f[0] - a[0], f[1] - a[1], f[2] - a[2]};
      det = u0[0] * (v0[1] * w0[2] - v0[2] * w0[1]) - u0[1] * (v0[0] * w0[2] - v0[2] * w0[0]) +
            u0[2] * (v0[0] * w0[1] - v0[1] * w0[0]);
    }
    if (det < 0) std::swap(c[1], c[2]);
  };

  for (int k = 0; k < (d == 3 ? n : 1); ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const int v0 = id(i, j, k), v1 = id(i + 1, j, k), v2 = id(i + 1, j + 1, k), v3 = id(i, j + 1, k);
        if (type == CellType::quad4) {
          m.cells.insert(m.cells.end(), {v0, v1, v2, v3});
        } else if (type == CellType::tri3) {
          int a[3] = {v0, v1, v2}, b[3] = {v0, v2, v3};
          orient(a, 3), orient(b, 3);
          m.cells.insert(m.cells.end(), a, a + 3);
          m.cells.insert(m.cells.end(), b, b + 3);
        } else {
          const int w0 = id(i, j, k + 1), w1 = id(i + 1, j, k + 1), w2 = id(i + 1, j + 1, k + 1),
                    w3 = id(i, j + 1, k + 1);
          if (type == CellType::hex8) {
            m.cells.insert(m.cells.end(), {v0, v1, v2, v3, w0, w1, w2, w3});
          } else {
            // Kuhn: one tet per axis order, along the path (0,0,0) -> (1,1,1).
            int axes[3] = {0, 1, 2};
            do {
              int c[4], off[3] = {0, 0, 0};
              c[0] = id(i, j, k);
              for (int s = 0; s < 3; ++s) {
                off[axes[s]] = 1;
                c[s + 1] = id(i + off[0], j + off[1], k + off[2]);
              }
              orient(c, 4);
              m.cells.insert(m.cells.end(), c, c + 4);
            } while (std::next_permutation(axes, axes + 3));
          }
        }
      }
  m.cell_material.assign(m.n_cells(), 1);
  m.material_names = {{"body", 1}};

  // Boundary facets: cell faces whose nodes all lie in one boundary plane.
  static const int tri_f[3][2] = {{0, 1}, {1, 2}, {2, 0}};
  static const int quad_f[4][2] = {{0, 1}, {1, 2}, {2, 3}, {3, 0}};
  static const int tet_f[4][3] = {{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {1, 2, 3}};
  static const int hex_f[6][4] = {{0, 3, 2, 1}, {0, 1, 5, 4}, {0, 4, 7, 3}, {1, 2, 6, 5}, {2, 3, 7, 6}, {4, 5, 6, 7}};
  const int npc = grid::nodes_per_cell(type);
  auto lattice = [&](int v, int c) { return c == 0 ? v % n1 : (c == 1 ? (v / n1) % n1 : v / (n1 * n1)); };
  auto add_faces = [&](const int* f, int n_faces, int nf) {
    for (int c = 0; c < m.n_cells(); ++c)
      for (int s = 0; s < n_faces; ++s) {
        const int* local = f + s * nf;
        for (int axis = 0; axis < d; ++axis)
          for (int side = 0; side < 2; ++side) {
            bool on = true;
            for (int a = 0; a < nf; ++a) on = on && lattice(m.cells[c * npc + local[a]], axis) == side * n;
            if (!on) continue;
            for (int a = 0; a < nf; ++a) m.facets.push_back(m.cells[c * npc + local[a]]);
            m.facet_tag.push_back(2 * axis + side + 1);
          }
      }
  };
  if (type == CellType::tri3) add_faces(&tri_f[0][0], 3, 2);
  if (type == CellType::quad4) add_faces(&quad_f[0][0], 4, 2);
  if (type == CellType::tet4) add_faces(&tet_f[0][0], 4, 3);
  if (type == CellType::hex8) add_faces(&hex_f[0][0], 6, 4);
  m.boundary_names = {{"left", 1}, {"right", 2}, {"bottom", 3}, {"top", 4}};
  if (d == 3) m.boundary_names.insert({{"front", 5}, {"back", 6}});
  return m;
}

/// Names of all boundaries of a structured mesh of dimension d.
inline std::vector<std::string> all_boundaries(int d) {
  std::vector<std::string> b{"left", "right", "bottom", "top"};
  if (d == 3) b.insert(b.end(), {"front", "back"});
  return b;
}

}  // namespace cmg::contact::test
