#include "contact/sparsity.hh"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "contact/detail/dof_map.hh"
#include "contact/detail/fe_values.hh"

namespace cmg::contact {

int NodeGraph::position(int node, int other) const {
  const int* begin = neighbors.data() + offsets[node];
  const int* end = neighbors.data() + offsets[node + 1];
  const int* it = std::lower_bound(begin, end, other);
  return (it != end && *it == other) ? static_cast<int>(it - begin) : -1;
}

NodeCells node_cells(const grid::Mesh& mesh) {
  const int n = mesh.n_nodes(), nc = mesh.n_cells(), npc = grid::nodes_per_cell(mesh.cell_type);
  NodeCells nc_map;
  nc_map.offsets.assign(n + 1, 0);
  for (int v : mesh.cells) {
    if (v < 0 || v >= n)
      throw std::runtime_error(mesh_label(mesh) + ": cell refers to node " + std::to_string(v) + " of " +
                               std::to_string(n));
    ++nc_map.offsets[v + 1];
  }
  for (int i = 0; i < n; ++i) nc_map.offsets[i + 1] += nc_map.offsets[i];
  nc_map.cells.resize(nc_map.offsets[n]);
  std::vector<int> fill(nc_map.offsets.begin(), nc_map.offsets.end() - 1);
  for (int c = 0; c < nc; ++c)
    for (int k = 0; k < npc; ++k) nc_map.cells[fill[mesh.cells[c * npc + k]]++] = c;
  return nc_map;
}

NodeGraph node_graph(const grid::Mesh& mesh) {
  const int n = mesh.n_nodes(), npc = grid::nodes_per_cell(mesh.cell_type);
  const NodeCells nc = node_cells(mesh);
  NodeGraph g;
  g.offsets.assign(n + 1, 0);
  // Typical degrees: 7 (tri), 9 (quad), ~15 (tet), 27 (hex); reserving avoids
  // most regrowth without a separate counting pass.
  const int typical = mesh.dim == 2 ? 9 : (mesh.cell_type == grid::CellType::hex8 ? 27 : 16);
  g.neighbors.reserve(static_cast<size_t>(n) * typical);
  std::vector<int> mark(n, -1);
  for (int i = 0; i < n; ++i) {
    const size_t start = g.neighbors.size();
    for (int p = nc.offsets[i]; p < nc.offsets[i + 1]; ++p) {
      const int* cell = mesh.cells.data() + static_cast<size_t>(nc.cells[p]) * npc;
      for (int k = 0; k < npc; ++k)
        if (mark[cell[k]] != i) {
          mark[cell[k]] = i;
          g.neighbors.push_back(cell[k]);
        }
    }
    if (g.neighbors.size() == start) g.neighbors.push_back(i);  // isolated node: keep a diagonal
    std::sort(g.neighbors.begin() + start, g.neighbors.end());
    g.offsets[i + 1] = static_cast<int>(g.neighbors.size());
  }
  g.neighbors.shrink_to_fit();
  return g;
}

solver::Matrix block_pattern(const NodeGraph& graph, int d) {
  const int n = graph.n_nodes();
  const DofMap dofs(n, d);
  const long long nnz = static_cast<long long>(graph.neighbors.size()) * d * d;
  if (nnz > 2147483647LL)
    throw std::runtime_error("stiffness pattern has " + std::to_string(nnz) + " entries, more than int indices allow");
  solver::Matrix A(dofs.n_dofs(), dofs.n_dofs());
  A.resizeNonZeros(static_cast<Eigen::Index>(nnz));
  int* outer = A.outerIndexPtr();
  int* inner = A.innerIndexPtr();
  outer[0] = 0;
  long long pos = 0;
  for (int i = 0; i < n; ++i) {
    const int* nb = graph.neighbors.data() + graph.offsets[i];
    const int deg = graph.degree(i);
    for (int c = 0; c < d; ++c) {
      for (int k = 0; k < deg; ++k)
        for (int c2 = 0; c2 < d; ++c2) inner[pos++] = dofs.dof(nb[k], c2);
      outer[dofs.dof(i, c) + 1] = static_cast<int>(pos);
    }
  }
  std::fill_n(A.valuePtr(), nnz, 0.0);
  return A;
}

solver::Matrix stiffness_pattern(const grid::Mesh& mesh, int block_size) {
  return block_pattern(node_graph(mesh), block_size);
}

}  // namespace cmg::contact
