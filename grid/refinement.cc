#include "grid/refinement.hh"

#include <algorithm>
#include <map>
#include <stdexcept>
#include <string>

#include "grid/gmsh_reader.hh"
#include "grid/topology.hh"

namespace cmg::grid {

namespace {

// Bey's children in terms of the parent's corners 0..3 and its edge midpoints
// 4 + k (k = local tet edge: x01, x02, x03, x12, x13, x23). Children 6 and 8
// of the paper have vertices 1 and 3 swapped (see the header).
constexpr int x01 = 4, x02 = 5, x03 = 6, x12 = 7, x13 = 8, x23 = 9;
constexpr int bey_children[8][4] = {{0, x01, x02, x03},   {x01, 1, x12, x13},   {x02, x12, 2, x23},
                                    {x03, x13, x23, 3},   {x01, x02, x03, x13}, {x01, x13, x12, x02},
                                    {x02, x03, x13, x23}, {x02, x23, x13, x12}};

// Red refinement of hex8 on the 3x3x3 lattice of the parent's corners, edge
// midpoints, face centres and centre. Each lattice point is identified once
// with (kind, local index): 0 = corner, 1 = edge, 2 = face, 3 = centre.
struct HexLattice {
  int kind[27], index[27];
  int child[8][8];  // lattice point of corner q of child k
  static int id(int i, int j, int k) { return i + 3 * j + 9 * k; }
  HexLattice() {
    // gmsh hex8 corner q sits at these 0/1 offsets.
    const int off[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    auto corner_at = [&](int i, int j, int k) {  // i, j, k in {0, 2}
      for (int q = 0; q < 8; ++q)
        if (2 * off[q][0] == i && 2 * off[q][1] == j && 2 * off[q][2] == k) return q;
      return -1;
    };
    for (int k = 0; k < 3; ++k)
      for (int j = 0; j < 3; ++j)
        for (int i = 0; i < 3; ++i) {
          const int p = id(i, j, k), ones = (i == 1) + (j == 1) + (k == 1);
          kind[p] = ones, index[p] = -1;
          if (ones == 0) index[p] = corner_at(i, j, k);
          if (ones == 1) {  // the edge joining the two corners around it
            int a[3] = {i, j, k}, b[3] = {i, j, k};
            for (int d = 0; d < 3; ++d)
              if (a[d] == 1) a[d] = 0, b[d] = 2;
            const int ca = corner_at(a[0], a[1], a[2]), cb = corner_at(b[0], b[1], b[2]);
            for (int e = 0; e < 12; ++e) {
              const auto ed = cell_edge(CellType::hex8, e);
              if ((ed[0] == ca && ed[1] == cb) || (ed[0] == cb && ed[1] == ca)) index[p] = e;
            }
          }
          if (ones == 2) {  // the face whose corners share the fixed coordinate
            const int d = i != 1 ? 0 : j != 1 ? 1 : 2, v = (d == 0 ? i : d == 1 ? j : k) / 2;
            for (int f = 0; f < 6; ++f) {
              int nodes[4];
              cell_facet(CellType::hex8, f, nodes);
              bool all = true;
              for (int n : nodes) all = all && off[n][d] == v;
              if (all) index[p] = f;
            }
          }
        }
    for (int c = 0; c < 8; ++c)
      for (int q = 0; q < 8; ++q) child[c][q] = id(off[c][0] + off[q][0], off[c][1] + off[q][1], off[c][2] + off[q][2]);
  }
};

const HexLattice& hex_lattice() {
  static const HexLattice l;
  return l;
}

[[noreturn]] void facet_not_in_mesh(const Mesh& m, int f) {
  throw std::runtime_error("refine_uniformly: mesh '" + m.source + "': facet " + std::to_string(f) +
                           " is not made of edges/faces of the cells");
}

bool same(const GeometricEntity& a, const GeometricEntity& b) { return a.dim == b.dim && a.tag == b.tag; }

}  // namespace

const char* name(TetRefinement r) { return r == TetRefinement::bey ? "bey" : "shortest-diagonal"; }

RefinedMesh refine_uniformly(const Mesh& coarse, const BoundaryProjector* projector, TetRefinement tet_rule) {
  const CellType ct = coarse.cell_type;
  const int nc = coarse.n_nodes(), ncell = coarse.n_cells(), npc = nodes_per_cell(ct);
  const EdgeNumbering E = number_edges(coarse);
  const int ne = E.n_edges(), nle = n_cell_edges(ct);
  FaceNumbering F;
  if (ct == CellType::hex8) F = number_quad_faces(coarse);
  const int nface = ct == CellType::hex8 ? F.n_faces() : ct == CellType::quad4 ? ncell : 0;
  const int ncentre = ct == CellType::hex8 ? ncell : 0;
  const int edge_base = nc, face_base = nc + ne, centre_base = face_base + nface;
  const int nf = centre_base + ncentre;

  RefinedMesh out;
  Mesh& fine = out.mesh;
  fine.dim = coarse.dim;
  fine.cell_type = ct;
  fine.material_names = coarse.material_names;
  fine.boundary_names = coarse.boundary_names;
  fine.lower_dimensional_names = coarse.lower_dimensional_names;
  fine.source = coarse.source;
  fine.bodies = coarse.bodies;

  // Prolongation rows in fine node order; its rows also give the positions.
  const size_t nnz = size_t(nc) + 2 * size_t(ne) + 4 * size_t(nface) + 8 * size_t(ncentre);
  NodeMatrix& P = out.prolongation;
  P.resize(nf, nc);
  P.resizeNonZeros(Eigen::Index(nnz));
  int* outer = P.outerIndexPtr();
  int* inner = P.innerIndexPtr();
  double* val = P.valuePtr();
  size_t pos = 0;
  auto add_row = [&](int r, const int* cols, int n) {
    outer[r] = int(pos);
    for (int i = 0; i < n; ++i) inner[pos] = cols[i], val[pos] = 1.0 / n, ++pos;
  };
  for (int v = 0; v < nc; ++v) add_row(v, &v, 1);
  for (int e = 0; e < ne; ++e) add_row(edge_base + e, E.edges[e].data(), 2);
  for (int f = 0; f < nface; ++f) {
    std::array<int, 4> q;
    if (ct == CellType::hex8)
      q = F.keys[f];
    else
      std::copy_n(coarse.cells.begin() + size_t(f) * 4, 4, q.begin()), std::sort(q.begin(), q.end());
    add_row(face_base + f, q.data(), 4);
  }
  for (int c = 0; c < ncentre; ++c) {
    std::array<int, 8> q;
    std::copy_n(coarse.cells.begin() + size_t(c) * 8, 8, q.begin());
    std::sort(q.begin(), q.end());
    add_row(centre_base + c, q.data(), 8);
  }
  outer[nf] = int(pos);

  fine.nodes.resize(nf);
  for (int r = 0; r < nf; ++r) {
    Point x{0.0, 0.0, 0.0};
    for (int k = outer[r]; k < outer[r + 1]; ++k)
      for (int j = 0; j < 3; ++j) x[j] += val[k] * coarse.nodes[inner[k]][j];
    fine.nodes[r] = x;
  }

  // Cells.
  const int nchild = (ct == CellType::tri3 || ct == CellType::quad4) ? 4 : 8;
  fine.cells.resize(size_t(ncell) * nchild * npc);
  fine.cell_material.resize(size_t(ncell) * nchild);
  const HexLattice& L = hex_lattice();
  const bool shortest_diagonal = tet_rule == TetRefinement::shortest_diagonal;
  for (int c = 0; c < ncell; ++c) {
    const int* v = coarse.cells.data() + size_t(c) * npc;
    const int* ce = E.cell_edges.data() + size_t(c) * nle;
    int* w = fine.cells.data() + size_t(c) * nchild * npc;
    std::fill_n(fine.cell_material.begin() + size_t(c) * nchild, nchild, coarse.cell_material[c]);
    switch (ct) {
      case CellType::tri3: {
        const int m01 = edge_base + ce[0], m12 = edge_base + ce[1], m20 = edge_base + ce[2];
        const int ch[4][3] = {{v[0], m01, m20}, {m01, v[1], m12}, {m20, m12, v[2]}, {m01, m12, m20}};
        std::copy(&ch[0][0], &ch[0][0] + 12, w);
        break;
      }
      case CellType::quad4: {
        const int m01 = edge_base + ce[0], m12 = edge_base + ce[1], m23 = edge_base + ce[2], m30 = edge_base + ce[3],
                  mc = face_base + c;
        const int ch[4][4] = {{v[0], m01, mc, m30}, {m01, v[1], m12, mc}, {mc, m12, v[2], m23}, {m30, mc, m23, v[3]}};
        std::copy(&ch[0][0], &ch[0][0] + 16, w);
        break;
      }
      case CellType::tet4: {
        const int local[10] = {v[0],
                               v[1],
                               v[2],
                               v[3],
                               edge_base + ce[0],
                               edge_base + ce[1],
                               edge_base + ce[2],
                               edge_base + ce[3],
                               edge_base + ce[4],
                               edge_base + ce[5]};
        if (!shortest_diagonal) {
          for (int k = 0; k < 8; ++k)
            for (int q = 0; q < 4; ++q) w[4 * k + q] = local[bey_children[k][q]];
          break;
        }
        // Shortest interior diagonal of the octahedron.
        auto mid = [&](int a, int b) {
          const Point& p = coarse.nodes[v[a]];
          const Point& q = coarse.nodes[v[b]];
          return Point{0.5 * (p[0] + q[0]), 0.5 * (p[1] + q[1]), 0.5 * (p[2] + q[2])};
        };
        auto dist2 = [](const Point& p, const Point& q) {
          return (p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]);
        };
        const double d0 = dist2(mid(0, 1), mid(2, 3)), d1 = dist2(mid(0, 2), mid(1, 3)),
                     d2 = dist2(mid(0, 3), mid(1, 2));
        // diagonal (p, q) and the equator cycle around it
        static const int diag[3][6] = {
            {x01, x23, x02, x03, x13, x12}, {x02, x13, x01, x03, x23, x12}, {x03, x12, x01, x02, x23, x13}};
        const int which = (d0 <= d1 && d0 <= d2) ? 0 : (d1 <= d2 ? 1 : 2);
        const int* dg = diag[which];
        int children[8][4] = {{0, x01, x02, x03}, {x01, 1, x12, x13}, {x02, x12, 2, x23}, {x03, x13, x23, 3}};
        for (int e = 0; e < 4; ++e) {
          children[4 + e][0] = dg[0];
          children[4 + e][1] = dg[1];
          children[4 + e][2] = dg[2 + e];
          children[4 + e][3] = dg[2 + (e + 1) % 4];
        }
        for (int k = 0; k < 8; ++k) {
          Point p[4];
          for (int q = 0; q < 4; ++q) {
            const int l = children[k][q];
            p[q] = l < 4 ? coarse.nodes[v[l]]
                         : (l == x01   ? mid(0, 1)
                            : l == x02 ? mid(0, 2)
                            : l == x03 ? mid(0, 3)
                            : l == x12 ? mid(1, 2)
                            : l == x13 ? mid(1, 3)
                                       : mid(2, 3));
          }
          double a[3], b[3], cc[3];
          for (int j = 0; j < 3; ++j) a[j] = p[1][j] - p[0][j], b[j] = p[2][j] - p[0][j], cc[j] = p[3][j] - p[0][j];
          const double det = a[0] * (b[1] * cc[2] - b[2] * cc[1]) - a[1] * (b[0] * cc[2] - b[2] * cc[0]) +
                             a[2] * (b[0] * cc[1] - b[1] * cc[0]);
          if (det < 0) std::swap(children[k][2], children[k][3]);
          for (int q = 0; q < 4; ++q) w[4 * k + q] = local[children[k][q]];
        }
        break;
      }
      case CellType::hex8: {
        int lattice[27];
        for (int p = 0; p < 27; ++p) {
          const int i = L.index[p];
          lattice[p] = L.kind[p] == 0   ? v[i]
                       : L.kind[p] == 1 ? edge_base + ce[i]
                       : L.kind[p] == 2 ? face_base + F.cell_faces[size_t(c) * 6 + i]
                                        : centre_base + c;
        }
        for (int k = 0; k < 8; ++k)
          for (int q = 0; q < 8; ++q) w[8 * k + q] = lattice[L.child[k][q]];
        break;
      }
    }
  }

  // Facets, and which CAD entity each new boundary node belongs to.
  const FacetType ft = facet_type(ct);
  const int npf = nodes_per_facet(ft), nfc = ft == FacetType::line2 ? 2 : 4;
  const int nfacet = coarse.n_facets();
  const bool has_entities = int(coarse.facet_entity.size()) == nfacet;
  const bool project = projector && has_entities;
  std::vector<GeometricEntity> edge_ent, edge_ent2, face_ent;
  if (project) {
    edge_ent.assign(ne, {}), edge_ent2.assign(ne, {});
    if (ft == FacetType::quad4) face_ent.assign(nface, {});
  }
  fine.facets.resize(size_t(nfacet) * nfc * npf);
  fine.facet_tag.resize(size_t(nfacet) * nfc);
  if (has_entities) fine.facet_entity.resize(size_t(nfacet) * nfc);
  for (int f = 0; f < nfacet; ++f) {
    const int* v = coarse.facets.data() + size_t(f) * npf;
    int* w = fine.facets.data() + size_t(f) * nfc * npf;
    std::fill_n(fine.facet_tag.begin() + size_t(f) * nfc, nfc, coarse.facet_tag[f]);
    if (has_entities) std::fill_n(fine.facet_entity.begin() + size_t(f) * nfc, nfc, coarse.facet_entity[f]);
    int edge[4];
    for (int k = 0; k < npf && (npf > 2 || k == 0); ++k) {
      edge[k] = E.find(v[k], v[(k + 1) % npf]);
      if (edge[k] < 0) facet_not_in_mesh(coarse, f);
      if (project && coarse.facet_entity[f].dim >= 0) {
        const GeometricEntity& ent = coarse.facet_entity[f];
        if (edge_ent[edge[k]].dim < 0)
          edge_ent[edge[k]] = ent;
        else if (!same(edge_ent[edge[k]], ent) && edge_ent2[edge[k]].dim < 0)
          edge_ent2[edge[k]] = ent;
      }
    }
    if (ft == FacetType::line2) {
      const int m = edge_base + edge[0];
      const int ch[4] = {v[0], m, m, v[1]};
      std::copy(ch, ch + 4, w);
    } else if (ft == FacetType::tri3) {
      const int ab = edge_base + edge[0], bc = edge_base + edge[1], ca = edge_base + edge[2];
      const int ch[12] = {v[0], ab, ca, ab, v[1], bc, ca, bc, v[2], ab, bc, ca};
      std::copy(ch, ch + 12, w);
    } else {
      const int face = F.find({v[0], v[1], v[2], v[3]});
      if (face < 0) facet_not_in_mesh(coarse, f);
      if (project && coarse.facet_entity[f].dim >= 0 && face_ent[face].dim < 0) face_ent[face] = coarse.facet_entity[f];
      const int ab = edge_base + edge[0], bc = edge_base + edge[1], cd = edge_base + edge[2], da = edge_base + edge[3],
                mc = face_base + face;
      const int ch[16] = {v[0], ab, mc, da, ab, v[1], bc, mc, mc, bc, v[2], cd, da, mc, cd, v[3]};
      std::copy(ch, ch + 16, w);
    }
  }

  if (project) {
    // Batch the projections per target entity.
    std::map<std::pair<int, int>, std::vector<int>> batches;
    for (int e = 0; e < ne; ++e) {
      if (edge_ent[e].dim < 0) continue;
      GeometricEntity target = edge_ent[e];
      if (edge_ent2[e].dim == 2 && target.dim == 2) {
        const GeometricEntity curve = projector->common_boundary(target, edge_ent2[e], fine.nodes[edge_base + e]);
        if (curve.dim >= 0) target = curve;
      }
      batches[{target.dim, target.tag}].push_back(edge_base + e);
    }
    for (int f = 0; f < int(face_ent.size()); ++f)
      if (face_ent[f].dim >= 0) batches[{face_ent[f].dim, face_ent[f].tag}].push_back(face_base + f);
    std::vector<Point> pts;
    for (const auto& [ent, nodes] : batches) {
      pts.resize(nodes.size());
      for (size_t i = 0; i < nodes.size(); ++i) pts[i] = fine.nodes[nodes[i]];
      projector->project({ent.first, ent.second}, pts);
      for (size_t i = 0; i < nodes.size(); ++i) fine.nodes[nodes[i]] = pts[i];
    }
  }
  if (!coarse.cell_body.empty()) {
    // Bodies are disjoint, so every new node lies inside one parent's body.
    fine.cell_body.resize(fine.n_cells());
    const int children = fine.n_cells() / std::max(ncell, 1);
    for (int c = 0; c < fine.n_cells(); ++c) fine.cell_body[c] = coarse.cell_body[c / children];
    fine.node_body.assign(fine.n_nodes(), 0);
    const int npf_cell = nodes_per_cell(ct);
    for (int c = 0; c < fine.n_cells(); ++c)
      for (int k = 0; k < npf_cell; ++k) fine.node_body[fine.cell_node(c, k)] = fine.cell_body[c];
  }
  return out;
}

}  // namespace cmg::grid
