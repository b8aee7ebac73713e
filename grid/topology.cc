#include "grid/topology.hh"

#include <algorithm>
#include <sstream>
#include <stdexcept>
#include <string>

namespace cmg::grid {

namespace {

// Tet edges in the order x01, x02, x03, x12, x13, x23 (refinement relies on it).
constexpr std::array<std::array<int, 2>, 3> tri_edges{{{0, 1}, {1, 2}, {2, 0}}};
constexpr std::array<std::array<int, 2>, 4> quad_edges{{{0, 1}, {1, 2}, {2, 3}, {3, 0}}};
constexpr std::array<std::array<int, 2>, 6> tet_edges{{{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}}};
constexpr std::array<std::array<int, 2>, 12> hex_edges{
    {{0, 1}, {0, 3}, {0, 4}, {1, 2}, {1, 5}, {2, 3}, {2, 6}, {3, 7}, {4, 5}, {4, 7}, {5, 6}, {6, 7}}};
// Outward-oriented faces (gmsh's face lists).
constexpr std::array<std::array<int, 3>, 4> tet_faces{{{0, 2, 1}, {0, 1, 3}, {0, 3, 2}, {3, 1, 2}}};
constexpr std::array<std::array<int, 4>, 6> hex_faces{
    {{0, 3, 2, 1}, {0, 1, 5, 4}, {0, 4, 7, 3}, {1, 2, 6, 5}, {2, 3, 7, 6}, {4, 5, 6, 7}}};

// Counting sort of items by a node index in [0, n): returns CSR offsets and
// the item order. Used instead of a comparison sort over all keys because the
// buckets are tiny, so the whole numbering is O(n) and cache friendly.
void bucket_by_node(const std::vector<int>& node_of_item, int n, std::vector<int>& offset, std::vector<int>& order) {
  offset.assign(n + 1, 0);
  for (int a : node_of_item) ++offset[a + 1];
  for (int i = 0; i < n; ++i) offset[i + 1] += offset[i];
  order.resize(node_of_item.size());
  std::vector<int> pos(offset.begin(), offset.end() - 1);
  for (size_t i = 0; i < node_of_item.size(); ++i) order[pos[node_of_item[i]]++] = int(i);
}

// Insertion sort of at most 4 entries (std::sort on a runtime-sized prefix of
// a std::array trips GCC 12's -Warray-bounds).
void sort_small(int* a, int n) {
  for (int i = 1; i < n; ++i)
    for (int j = i; j > 0 && a[j - 1] > a[j]; --j) std::swap(a[j - 1], a[j]);
}

}  // namespace

int n_cell_edges(CellType t) {
  switch (t) {
    case CellType::tri3:
      return 3;
    case CellType::quad4:
      return 4;
    case CellType::tet4:
      return 6;
    case CellType::hex8:
      return 12;
  }
  return 0;
}

std::array<int, 2> cell_edge(CellType t, int e) {
  switch (t) {
    case CellType::tri3:
      return tri_edges[e];
    case CellType::quad4:
      return quad_edges[e];
    case CellType::tet4:
      return tet_edges[e];
    case CellType::hex8:
      return hex_edges[e];
  }
  return {0, 0};
}

int n_cell_facets(CellType t) {
  switch (t) {
    case CellType::tri3:
      return 3;
    case CellType::quad4:
      return 4;
    case CellType::tet4:
      return 4;
    case CellType::hex8:
      return 6;
  }
  return 0;
}

int cell_facet(CellType t, int f, int* local_nodes) {
  switch (t) {
    case CellType::tri3:
    case CellType::quad4: {
      const auto e = cell_edge(t, f);
      local_nodes[0] = e[0], local_nodes[1] = e[1];
      return 2;
    }
    case CellType::tet4:
      std::copy(tet_faces[f].begin(), tet_faces[f].end(), local_nodes);
      return 3;
    case CellType::hex8:
      std::copy(hex_faces[f].begin(), hex_faces[f].end(), local_nodes);
      return 4;
  }
  return 0;
}

int EdgeNumbering::find(int a, int b) const {
  const std::array<int, 2> key{std::min(a, b), std::max(a, b)};
  auto it = std::lower_bound(edges.begin(), edges.end(), key);
  return (it != edges.end() && *it == key) ? int(it - edges.begin()) : -1;
}

EdgeNumbering number_edges(const Mesh& mesh) {
  const int ne_local = n_cell_edges(mesh.cell_type), nc = mesh.n_cells();
  const int npc = nodes_per_cell(mesh.cell_type);
  const size_t n_slots = size_t(nc) * ne_local;
  std::vector<int> lo(n_slots), hi(n_slots);
  for (int c = 0; c < nc; ++c)
    for (int k = 0; k < ne_local; ++k) {
      const auto e = cell_edge(mesh.cell_type, k);
      const int a = mesh.cells[size_t(c) * npc + e[0]], b = mesh.cells[size_t(c) * npc + e[1]];
      lo[size_t(c) * ne_local + k] = std::min(a, b);
      hi[size_t(c) * ne_local + k] = std::max(a, b);
    }
  std::vector<int> offset, order;
  bucket_by_node(lo, mesh.n_nodes(), offset, order);
  EdgeNumbering num;
  num.cell_edges.assign(n_slots, -1);
  num.edges.reserve(n_slots / 4);
  for (int a = 0; a < mesh.n_nodes(); ++a) {
    auto first = order.begin() + offset[a], last = order.begin() + offset[a + 1];
    std::sort(first, last, [&](int s, int t) { return hi[s] < hi[t]; });
    for (auto it = first; it != last; ++it) {
      if (it == first || hi[*it] != hi[*(it - 1)]) num.edges.push_back({a, hi[*it]});
      num.cell_edges[*it] = num.n_edges() - 1;
    }
  }
  return num;
}

int FaceNumbering::find(std::array<int, 4> nodes) const {
  std::sort(nodes.begin(), nodes.end());
  auto it = std::lower_bound(keys.begin(), keys.end(), nodes);
  return (it != keys.end() && *it == nodes) ? int(it - keys.begin()) : -1;
}

FaceNumbering number_quad_faces(const Mesh& mesh) {
  if (mesh.cell_type != CellType::hex8)
    throw std::invalid_argument("number_quad_faces: mesh '" + mesh.source + "' is not hex8");
  const int nc = mesh.n_cells();
  const size_t n_slots = size_t(nc) * 6;
  std::vector<std::array<int, 4>> key(n_slots);
  std::vector<int> lo(n_slots);
  for (int c = 0; c < nc; ++c)
    for (int k = 0; k < 6; ++k) {
      auto& q = key[size_t(c) * 6 + k];
      for (int i = 0; i < 4; ++i) q[i] = mesh.cells[size_t(c) * 8 + hex_faces[k][i]];
      std::sort(q.begin(), q.end());
      lo[size_t(c) * 6 + k] = q[0];
    }
  std::vector<int> offset, order;
  bucket_by_node(lo, mesh.n_nodes(), offset, order);
  FaceNumbering num;
  num.cell_faces.assign(n_slots, -1);
  for (int a = 0; a < mesh.n_nodes(); ++a) {
    auto first = order.begin() + offset[a], last = order.begin() + offset[a + 1];
    std::sort(first, last, [&](int s, int t) { return key[s] < key[t]; });
    for (auto it = first; it != last; ++it) {
      if (it == first || key[*it] != key[*(it - 1)]) num.keys.push_back(key[*it]);
      num.cell_faces[*it] = num.n_faces() - 1;
    }
  }
  return num;
}

FacetCells match_facets_to_cells(const Mesh& mesh) {
  const int nf = mesh.n_facets(), npf = nodes_per_facet(facet_type(mesh.cell_type));
  const int npc = nodes_per_cell(mesh.cell_type), nlf = n_cell_facets(mesh.cell_type);
  // Bucket the facets by their smallest node, then visit every cell facet once.
  std::vector<std::array<int, 4>> key(nf, {-1, -1, -1, -1});
  std::vector<int> lo(nf);
  for (int f = 0; f < nf; ++f) {
    std::copy_n(mesh.facets.begin() + size_t(f) * npf, npf, key[f].begin());
    sort_small(key[f].data(), npf);
    lo[f] = key[f][0];
  }
  std::vector<int> offset, order;
  bucket_by_node(lo, mesh.n_nodes(), offset, order);
  FacetCells fc;
  fc.cell.assign(nf, -1);
  fc.local_facet.assign(nf, -1);
  fc.n_cells.assign(nf, 0);
  int local[4];
  for (int c = 0; c < mesh.n_cells(); ++c)
    for (int k = 0; k < nlf; ++k) {
      cell_facet(mesh.cell_type, k, local);
      std::array<int, 4> q{-1, -1, -1, -1};
      for (int i = 0; i < npf; ++i) q[i] = mesh.cells[size_t(c) * npc + local[i]];
      sort_small(q.data(), npf);
      for (int i = offset[q[0]]; i < offset[q[0] + 1]; ++i) {
        const int f = order[i];
        if (key[f] != q) continue;
        if (fc.cell[f] < 0) fc.cell[f] = c, fc.local_facet[f] = k;
        ++fc.n_cells[f];
      }
    }
  for (int f = 0; f < nf; ++f)
    if (fc.cell[f] < 0) {
      std::ostringstream msg;
      msg << "mesh '" << mesh.source << "': boundary " << facet_label(mesh, f) << " (physical tag " << mesh.facet_tag[f]
          << ", ";
      for (int i = 0; i < npf; ++i) msg << (i ? ", " : "") << node_label(mesh, mesh.facets[size_t(f) * npf + i]);
      msg << ") is not a face of any cell";
      throw std::runtime_error(msg.str());
    }
  return fc;
}

void orient_facets_outward(Mesh& mesh) {
  const FacetCells fc = match_facets_to_cells(mesh);
  const int npf = nodes_per_facet(facet_type(mesh.cell_type));
  const int npc = nodes_per_cell(mesh.cell_type);
  int local[4];
  for (int f = 0; f < mesh.n_facets(); ++f) {
    cell_facet(mesh.cell_type, fc.local_facet[f], local);
    int* nodes = mesh.facets.data() + size_t(f) * npf;
    // Write the cell's own outward ordering, rotated to start at the facet's
    // first node (keeps the first node stable for readers of the file).
    int start = 0;
    for (int i = 0; i < npf; ++i)
      if (mesh.cells[size_t(fc.cell[f]) * npc + local[i]] == nodes[0]) start = i;
    for (int i = 0; i < npf; ++i) nodes[i] = mesh.cells[size_t(fc.cell[f]) * npc + local[(start + i) % npf]];
  }
}

}  // namespace cmg::grid
