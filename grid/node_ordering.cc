#include "grid/node_ordering.hh"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace cmg::grid {

const char* name(NodeOrdering o) { return o == NodeOrdering::breadth_first ? "breadth-first" : "refinement"; }

namespace {

/// Node -> cells incidence (CSR): the cells of node v are
/// cell_of[first[v] .. first[v+1]).
struct NodeCells {
  std::vector<int> first, cell_of;
};

NodeCells node_cells(const Mesh& mesh) {
  const int n = mesh.n_nodes(), npc = nodes_per_cell(mesh.cell_type);
  NodeCells nc;
  nc.first.assign(n + 1, 0);
  for (int v : mesh.cells) ++nc.first[v + 1];
  for (int v = 0; v < n; ++v) nc.first[v + 1] += nc.first[v];
  nc.cell_of.resize(mesh.cells.size());
  std::vector<int> fill(nc.first.begin(), nc.first.end() - 1);
  for (std::size_t k = 0; k < mesh.cells.size(); ++k) nc.cell_of[fill[mesh.cells[k]]++] = static_cast<int>(k) / npc;
  return nc;
}

/// Breadth-first search from `start` through the cells, appending the
/// nodes it reaches to `order` and marking them with `mark`; returns the
/// index in `order` where this search began.
std::size_t search(const Mesh& mesh, const NodeCells& nc, int start, int mark, std::vector<int>& seen,
                   std::vector<int>& order) {
  const int npc = nodes_per_cell(mesh.cell_type);
  const std::size_t begin = order.size();
  seen[start] = mark;
  order.push_back(start);
  for (std::size_t head = begin; head < order.size(); ++head) {
    const int v = order[head];
    for (int k = nc.first[v]; k < nc.first[v + 1]; ++k) {
      const int* cell = mesh.cells.data() + static_cast<std::size_t>(nc.cell_of[k]) * npc;
      for (int j = 0; j < npc; ++j)
        if (seen[cell[j]] != mark) {
          seen[cell[j]] = mark;
          order.push_back(cell[j]);
        }
    }
  }
  return begin;
}

}  // namespace

std::vector<int> breadth_first_numbering(const Mesh& mesh, bool peripheral_start) {
  const int n = mesh.n_nodes();
  const NodeCells nc = node_cells(mesh);
  std::vector<int> seen(n, 0), order;
  order.reserve(n);
  int mark = 0;
  for (int v = 0; v < n; ++v) {
    if (seen[v] != 0 || nc.first[v] == nc.first[v + 1]) continue;
    int start = v;
    if (peripheral_start) {
      // One sweep of George & Liu: the node the search from v reaches last
      // lies on the far side of the component; the search from there is the
      // numbering (the first search's nodes are taken back).
      const std::size_t begin = search(mesh, nc, v, ++mark, seen, order);
      start = order.back();
      order.resize(begin);
    }
    search(mesh, nc, start, ++mark, seen, order);
  }
  for (int v = 0; v < n; ++v)
    if (nc.first[v] == nc.first[v + 1]) order.push_back(v);
  std::vector<int> new_number(n);
  for (int k = 0; k < n; ++k) new_number[order[k]] = k;
  return new_number;
}

void renumber_nodes(Mesh& mesh, const std::vector<int>& new_number) {
  const int n = mesh.n_nodes();
  if (static_cast<int>(new_number.size()) != n)
    throw std::invalid_argument("renumber_nodes: " + std::to_string(new_number.size()) + " numbers for " +
                                std::to_string(n) + " nodes");
  std::vector<char> taken(n, 0);
  for (int v = 0; v < n; ++v) {
    const int w = new_number[v];
    if (w < 0 || w >= n || taken[w])
      throw std::invalid_argument("renumber_nodes: not a permutation (node " + std::to_string(v) + " -> " +
                                  std::to_string(w) + ")");
    taken[w] = 1;
  }
  auto permute = [&](auto& per_node) {
    if (per_node.empty()) return;
    std::remove_reference_t<decltype(per_node)> out(per_node.size());
    for (int v = 0; v < n; ++v) out[new_number[v]] = per_node[v];
    per_node.swap(out);
  };
  permute(mesh.nodes);
  permute(mesh.node_body);
  permute(mesh.node_file_tag);
  for (int& v : mesh.cells) v = new_number[v];
  for (int& v : mesh.facets) v = new_number[v];
}

void order_cells_by_nodes(Mesh& mesh) {
  const int n = mesh.n_nodes(), nc = mesh.n_cells(), npc = nodes_per_cell(mesh.cell_type);
  auto smallest = [&](int c) {
    const int* v = mesh.cells.data() + static_cast<std::size_t>(c) * npc;
    int m = v[0];
    for (int a = 1; a < npc; ++a) m = std::min(m, v[a]);
    return m;
  };
  std::vector<int> first(n + 1, 0), order(nc);
  for (int c = 0; c < nc; ++c) ++first[smallest(c) + 1];
  for (int v = 0; v < n; ++v) first[v + 1] += first[v];
  for (int c = 0; c < nc; ++c) order[first[smallest(c)]++] = c;  // order[k]: the old cell now k-th
  auto permute = [&](auto& per_cell, int width) {
    if (per_cell.empty()) return;
    std::remove_reference_t<decltype(per_cell)> out(per_cell.size());
    for (int k = 0; k < nc; ++k)
      std::copy_n(per_cell.begin() + static_cast<std::ptrdiff_t>(order[k]) * width, width,
                  out.begin() + static_cast<std::ptrdiff_t>(k) * width);
    per_cell.swap(out);
  };
  permute(mesh.cells, npc);
  permute(mesh.cell_material, 1);
  permute(mesh.cell_body, 1);
  permute(mesh.cell_file_tag, 1);
}

}  // namespace cmg::grid
