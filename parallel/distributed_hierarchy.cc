#include "parallel/distributed_hierarchy.hh"

#include <fmt/format.h>
#include <metis.h>

#include <algorithm>
#include <array>
#include <bit>
#include <cstdint>
#include <numeric>
#include <span>
#include <stdexcept>
#include <unordered_map>

#include "grid/node_ordering.hh"
#include "grid/refinement.hh"
#include "parallel/mpi_check.hh"

namespace cmg::parallel {
namespace {

int children_per_cell(grid::CellType t) { return (t == grid::CellType::tri3 || t == grid::CellType::quad4) ? 4 : 8; }

/// Cells around each node (CSR by counting).
struct NodeCells {
  std::vector<int> start, cells;
  NodeCells(const grid::Mesh& m) : start(m.n_nodes() + 1, 0) {
    const int npc = grid::nodes_per_cell(m.cell_type);
    for (int v : m.cells) ++start[v + 1];
    std::partial_sum(start.begin(), start.end(), start.begin());
    cells.resize(m.cells.size());
    std::vector<int> next(start.begin(), start.end() - 1);
    for (int c = 0; c < m.n_cells(); ++c)
      for (int k = 0; k < npc; ++k) cells[next[m.cell_node(c, k)]++] = c;
  }
  std::span<const int> of(int v) const { return {cells.data() + start[v], cells.data() + start[v + 1]}; }
};

/// A rank's part of `src`: its cells, two layers of ghost cells, their nodes
/// (owned first) and the facets that are faces of kept cells.
struct Extracted {
  grid::Mesh mesh;
  std::vector<int> node_source;  // local node → node of src
  std::vector<int> cell_owner;
  int n_owned_cells = 0, n_owned_nodes = 0;
};

/// Per cell of src: 0 owned by `rank`, 1 and 2 the ghost layers (cells
/// sharing a node with a cell of the layer before), 3 not kept.
std::vector<char> ghost_layers(const grid::Mesh& src, const NodeCells& around, const std::vector<int>& src_owner,
                               int rank) {
  const int npc = grid::nodes_per_cell(src.cell_type);
  std::vector<char> layer(src.n_cells(), 3);
  for (int c = 0; c < src.n_cells(); ++c)
    if (src_owner[c] == rank) layer[c] = 0;
  for (char from = 0; from < 2; ++from) {
    std::vector<int> next;
    for (int c = 0; c < src.n_cells(); ++c) {
      if (layer[c] != from) continue;
      for (int k = 0; k < npc; ++k)
        for (int c2 : around.of(src.cell_node(c, k)))
          if (layer[c2] == 3) next.push_back(c2);
    }
    for (int c2 : next) layer[c2] = static_cast<char>(from + 1);
  }
  return layer;
}

/// The facets of src that are faces of kept cells (refinement needs that),
/// renumbered by `local`, into m.
void copy_facets_of_kept_cells(const grid::Mesh& src, const NodeCells& around, const std::vector<int>& kept_cells,
                               const std::vector<int>& local, grid::Mesh& m) {
  const int npc = grid::nodes_per_cell(src.cell_type);
  std::vector<char> kept(src.n_cells(), 0);
  for (int c : kept_cells) kept[c] = 1;
  const int npf = grid::nodes_per_facet(grid::facet_type(src.cell_type));
  for (int f = 0; f < src.n_facets(); ++f) {
    bool all = true;
    for (int k = 0; k < npf && all; ++k) all = local[src.facet_node(f, k)] >= 0;
    if (!all) continue;
    bool face = false;
    for (int c : around.of(src.facet_node(f, 0))) {
      if (!kept[c]) continue;
      int hits = 0;
      for (int k = 0; k < npf; ++k)
        for (int j = 0; j < npc; ++j) hits += src.cell_node(c, j) == src.facet_node(f, k);
      if (hits == npf) {
        face = true;
        break;
      }
    }
    if (!face) continue;
    for (int k = 0; k < npf; ++k) m.facets.push_back(local[src.facet_node(f, k)]);
    m.facet_tag.push_back(src.facet_tag[f]);
    if (!src.facet_entity.empty()) m.facet_entity.push_back(src.facet_entity[f]);
  }
}

/// Breadth-first inside the owned nodes and inside the copies, for the
/// locality of every sparse kernel (grid/node_ordering.hh; as the serial
/// hierarchy numbers its levels). Owned nodes stay first.
void number_breadth_first(Extracted& part, bool peripheral_start) {
  const std::vector<int> bfs = grid::breadth_first_numbering(part.mesh, peripheral_start);
  std::vector<int> order(part.mesh.n_nodes());
  std::iota(order.begin(), order.end(), 0);
  auto by_bfs = [&](int a, int b) { return bfs[a] < bfs[b]; };
  std::sort(order.begin(), order.begin() + part.n_owned_nodes, by_bfs);
  std::sort(order.begin() + part.n_owned_nodes, order.end(), by_bfs);
  std::vector<int> new_number(part.mesh.n_nodes());
  for (int k = 0; k < part.mesh.n_nodes(); ++k) new_number[order[k]] = k;
  grid::renumber_nodes(part.mesh, new_number);
  std::vector<int> source(part.node_source.size());
  for (int v = 0; v < part.mesh.n_nodes(); ++v) source[new_number[v]] = part.node_source[v];
  part.node_source = std::move(source);
}

Extracted extract(const grid::Mesh& src, const std::vector<int>& src_owner, int rank, bool peripheral_start) {
  const int npc = grid::nodes_per_cell(src.cell_type);
  const NodeCells around(src);
  const std::vector<char> layer = ghost_layers(src, around, src_owner, rank);
  Extracted out;
  std::vector<int> kept_cells;
  for (int pass = 0; pass < 2; ++pass)
    for (int c = 0; c < src.n_cells(); ++c)
      if ((pass == 0) == (layer[c] == 0) && layer[c] != 3) kept_cells.push_back(c);
  for (int c : kept_cells) out.n_owned_cells += layer[c] == 0;

  // Owner of a node: the lowest rank owning a cell around it (exact for the
  // nodes of owned cells: all their cells are in src).
  std::vector<int> local(src.n_nodes(), -1);
  std::vector<char> used(src.n_nodes(), 0);
  for (int c : kept_cells)
    for (int k = 0; k < npc; ++k) used[src.cell_node(c, k)] = 1;
  std::vector<char> owned(src.n_nodes(), 0);
  for (int v = 0; v < src.n_nodes(); ++v) {
    if (!used[v]) continue;
    int lowest = rank;
    bool mine = false;
    for (int c : around.of(v)) {
      lowest = std::min(lowest, src_owner[c]);
      mine = mine || src_owner[c] == rank;
    }
    owned[v] = mine && lowest == rank;
  }
  for (int pass = 0; pass < 2; ++pass)
    for (int v = 0; v < src.n_nodes(); ++v)
      if (used[v] && (owned[v] != 0) == (pass == 0)) {
        local[v] = static_cast<int>(out.node_source.size());
        out.node_source.push_back(v);
        out.n_owned_nodes += pass == 0;
      }

  grid::Mesh& m = out.mesh;
  m.dim = src.dim;
  m.cell_type = src.cell_type;
  m.material_names = src.material_names;
  m.boundary_names = src.boundary_names;
  m.lower_dimensional_names = src.lower_dimensional_names;
  m.source = src.source;
  m.bodies = src.bodies;
  m.nodes.reserve(out.node_source.size());
  for (int v : out.node_source) m.nodes.push_back(src.nodes[v]);
  if (!src.node_body.empty())
    for (int v : out.node_source) m.node_body.push_back(src.node_body[v]);
  for (int c : kept_cells) {
    for (int k = 0; k < npc; ++k) m.cells.push_back(local[src.cell_node(c, k)]);
    m.cell_material.push_back(src.cell_material[c]);
    if (!src.cell_body.empty()) m.cell_body.push_back(src.cell_body[c]);
    out.cell_owner.push_back(src_owner[c]);
  }
  copy_facets_of_kept_cells(src, around, kept_cells, local, m);
  number_breadth_first(out, peripheral_start);
  return out;
}

/// A node's identity across ranks: its parents' global numbers, sorted,
/// padded with −1 (or its coarse-mesh index on the coarsest level).
using Key = std::array<long, 8>;

int rendezvous_rank(const Key& k, int n_ranks) {
  std::uint64_t h = 1469598103934665603ull;
  for (long x : k) {
    h ^= static_cast<std::uint64_t>(x) + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
    h *= 1099511628211ull;
  }
  return static_cast<int>(h % static_cast<std::uint64_t>(n_ranks));
}

struct KeyHash {
  std::size_t operator()(const Key& k) const { return static_cast<std::size_t>(rendezvous_rank(k, 1 << 30)); }
};

/// Sends items[i] (`width` longs each) to rank dest[i]; returns what this
/// rank receives, grouped by source rank (counts per source in `from`).
std::vector<long> exchange(MPI_Comm comm, int n_ranks, const std::vector<int>& dest, const std::vector<long>& items,
                           int width, std::vector<int>& from_counts) {
  std::vector<int> send_counts(n_ranks, 0), order(dest.size());
  for (int d : dest) send_counts[d] += width;
  std::vector<int> send_displ(n_ranks + 1, 0);
  std::partial_sum(send_counts.begin(), send_counts.end(), send_displ.begin() + 1);
  std::vector<long> send(items.size());
  std::vector<int> next(send_displ.begin(), send_displ.end() - 1);
  for (std::size_t i = 0; i < dest.size(); ++i) {
    std::copy_n(items.begin() + static_cast<long>(i) * width, width, send.begin() + next[dest[i]]);
    next[dest[i]] += width;
  }
  from_counts.assign(n_ranks, 0);
  check_mpi(MPI_Alltoall(send_counts.data(), 1, MPI_INT, from_counts.data(), 1, MPI_INT, comm), "MPI_Alltoall");
  std::vector<int> recv_displ(n_ranks + 1, 0);
  std::partial_sum(from_counts.begin(), from_counts.end(), recv_displ.begin() + 1);
  std::vector<long> recv(recv_displ.back());
  check_mpi(MPI_Alltoallv(send.data(), send_counts.data(), send_displ.data(), MPI_LONG, recv.data(), from_counts.data(),
                          recv_displ.data(), MPI_LONG, comm),
            "MPI_Alltoallv");
  return recv;
}

/// Global numbers and owner coordinates of the copies: owners publish
/// (key, number, coordinates) to the key's rendezvous rank, copies ask there.
/// The local nodes another rank can hold as a copy: those within two cell
/// layers (the ghost depth of extract) of a cell this rank does not own. (A
/// copy of v on rank q lies in a cell of q's mesh, at most two layers from
/// q's own cells, so some cell not owned here is at most two layers from v.)
std::vector<char> near_foreign_cells(const DistributedLevel& lev, int rank) {
  const grid::Mesh& m = lev.mesh;
  const int npc = grid::nodes_per_cell(m.cell_type);
  std::vector<char> near(m.n_nodes(), 0);
  for (int c = 0; c < m.n_cells(); ++c)
    if (lev.cell_owner[c] != rank)
      for (int k = 0; k < npc; ++k) near[m.cell_node(c, k)] = 1;
  for (int layer = 0; layer < 2; ++layer) {
    std::vector<char> next = near;
    for (int c = 0; c < m.n_cells(); ++c) {
      bool touches = false;
      for (int k = 0; k < npc && !touches; ++k) touches = near[m.cell_node(c, k)];
      if (touches)
        for (int k = 0; k < npc; ++k) next[m.cell_node(c, k)] = 1;
    }
    near.swap(next);
  }
  return near;
}

// Only the owned nodes near a foreign cell are published; the rest stay
// off the rendezvous.
void number_copies(MPI_Comm comm, int n_ranks, const std::vector<Key>& keys, DistributedLevel& lev) {
  constexpr int kW = 8 + 1 + 3;  // key, global number, coordinates (as bits)
  const int n = lev.mesh.n_nodes();
  if (n_ranks == 1 && n == lev.n_owned_nodes) return;  // no copies: nothing to ask (1 rank: 0.3 s at 386,657 nodes)
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  const std::vector<char> near = near_foreign_cells(lev, rank);
  std::vector<int> dest;
  std::vector<long> items;
  for (int v = 0; v < lev.n_owned_nodes; ++v) {
    if (!near[v]) continue;
    dest.push_back(rendezvous_rank(keys[v], n_ranks));
    items.insert(items.end(), keys[v].begin(), keys[v].end());
    items.push_back(lev.node_global[v]);
    for (double x : lev.mesh.nodes[v]) items.push_back(std::bit_cast<long>(x));
  }
  std::vector<int> counts;
  const std::vector<long> published = exchange(comm, n_ranks, dest, items, kW, counts);
  std::unordered_map<Key, std::size_t, KeyHash> where;  // key → offset in published
  for (std::size_t i = 0; i < published.size(); i += kW) {
    Key k;
    std::copy_n(published.begin() + static_cast<long>(i), 8, k.begin());
    if (!where.emplace(k, i).second)
      throw std::logic_error("DistributedGridHierarchy: a node is owned by two ranks (inconsistent ownership)");
  }
  // Queries: the copies' keys.
  dest.clear();
  items.clear();
  for (int v = lev.n_owned_nodes; v < n; ++v) {
    dest.push_back(rendezvous_rank(keys[v], n_ranks));
    items.insert(items.end(), keys[v].begin(), keys[v].end());
  }
  std::vector<int> query_counts;
  const std::vector<long> queries = exchange(comm, n_ranks, dest, items, 8, query_counts);
  // Answers go back to the asking rank, in the order asked.
  std::vector<int> answer_dest;
  std::vector<long> answers;
  int source = 0;
  long left = query_counts.empty() ? 0 : query_counts[0];
  for (std::size_t i = 0; i < queries.size(); i += 8) {
    while (left == 0) left = query_counts[++source];
    left -= 8;
    Key k;
    std::copy_n(queries.begin() + static_cast<long>(i), 8, k.begin());
    auto it = where.find(k);
    if (it == where.end())
      throw std::logic_error("DistributedGridHierarchy: a node copy has no owner (inconsistent ownership)");
    answer_dest.push_back(source);
    answers.insert(answers.end(), published.begin() + static_cast<long>(it->second) + 8,
                   published.begin() + static_cast<long>(it->second) + kW);
  }
  std::vector<int> answer_counts;
  const std::vector<long> got = exchange(comm, n_ranks, answer_dest, answers, 4, answer_counts);
  // Answers arrive grouped by rendezvous rank, each group in the order this
  // rank asked it: walk the copies in the same grouping.
  std::vector<long> offset(n_ranks + 1, 0);
  for (int r = 0; r < n_ranks; ++r) offset[r + 1] = offset[r] + answer_counts[r];
  for (int v = lev.n_owned_nodes; v < n; ++v) {
    const int r = rendezvous_rank(keys[v], n_ranks);
    const long at = offset[r];
    offset[r] += 4;
    lev.node_global[v] = got[at];
    for (int d = 0; d < 3; ++d) lev.mesh.nodes[v][d] = std::bit_cast<double>(got[at + 1 + d]);
  }
}

/// The level from a rank's part: global numbers of owned nodes by prefix
/// sums, of copies by the rendezvous.
DistributedLevel make_level(MPI_Comm comm, int n_ranks, Extracted part, const std::vector<Key>& keys) {
  DistributedLevel lev;
  lev.mesh = std::move(part.mesh);
  lev.cell_owner = std::move(part.cell_owner);
  lev.n_owned_cells = part.n_owned_cells;
  lev.n_owned_nodes = part.n_owned_nodes;
  long owned = lev.n_owned_nodes, cells = lev.n_owned_cells;
  check_mpi(MPI_Exscan(&owned, &lev.first_node, 1, MPI_LONG, MPI_SUM, comm), "MPI_Exscan");
  int rank = 0;
  MPI_Comm_rank(comm, &rank);
  if (rank == 0) lev.first_node = 0;  // MPI_Exscan leaves rank 0's result undefined
  check_mpi(MPI_Allreduce(&owned, &lev.n_global_nodes, 1, MPI_LONG, MPI_SUM, comm), "MPI_Allreduce");
  check_mpi(MPI_Allreduce(&cells, &lev.n_global_cells, 1, MPI_LONG, MPI_SUM, comm), "MPI_Allreduce");
  lev.node_global.assign(lev.mesh.n_nodes(), -1);
  for (int v = 0; v < lev.n_owned_nodes; ++v) lev.node_global[v] = lev.first_node + v;
  number_copies(comm, n_ranks, keys, lev);
  return lev;
}

}  // namespace

std::vector<int> partition_cells(const grid::Mesh& mesh, int n_parts) {
  const int n_cells = mesh.n_cells();
  if (n_parts < 1 || n_cells < n_parts)
    throw std::invalid_argument(fmt::format("partition_cells: {} cells cannot be cut into {} parts", n_cells, n_parts));
  std::vector<int> part(n_cells, 0);
  if (n_parts == 1) return part;
  const int npc = grid::nodes_per_cell(mesh.cell_type);
  idx_t ne = n_cells, nn = mesh.n_nodes(), ncommon = grid::nodes_per_facet(grid::facet_type(mesh.cell_type));
  idx_t nparts = n_parts, objval = 0;
  std::vector<idx_t> eptr(n_cells + 1), eind(mesh.cells.begin(), mesh.cells.end()), epart(n_cells), npart(nn);
  for (int c = 0; c <= n_cells; ++c) eptr[c] = static_cast<idx_t>(c) * npc;
  idx_t options[METIS_NOPTIONS];
  METIS_SetDefaultOptions(options);
  options[METIS_OPTION_SEED] = 1;  // the same cut on every run
  const int status = METIS_PartMeshDual(&ne, &nn, eptr.data(), eind.data(), nullptr, nullptr, &ncommon, &nparts,
                                        nullptr, options, &objval, epart.data(), npart.data());
  if (status != METIS_OK) throw std::runtime_error(fmt::format("METIS_PartMeshDual failed (status {})", status));
  std::copy(epart.begin(), epart.end(), part.begin());
  return part;
}

DistributedGridHierarchy::DistributedGridHierarchy(MPI_Comm comm, const grid::Mesh& coarse, int n_refinements,
                                                   const grid::BoundaryProjector* projector,
                                                   grid::TetRefinement tet_rule, int min_cells_per_rank)
    : comm_(comm) {
  if (n_refinements < 0) throw std::invalid_argument("DistributedGridHierarchy: n_refinements < 0");
  MPI_Comm_rank(comm, &rank_);
  MPI_Comm_size(comm, &n_ranks_);
  grid::Mesh base = coarse;
  while (base.n_cells() < std::max(1, min_cells_per_rank) * n_ranks_ && replicated_ < n_refinements) {
    base = grid::refine_uniformly(base, projector, tet_rule).mesh;
    ++replicated_;
  }
  if (base.n_cells() < n_ranks_)
    throw std::invalid_argument(fmt::format("{}: {} cells after {} refinements, too few for {} ranks", coarse.source,
                                            base.n_cells(), replicated_, n_ranks_));
  std::vector<int> owner(base.n_cells());
  if (rank_ == 0) owner = partition_cells(base, n_ranks_);
  check_mpi(MPI_Bcast(owner.data(), base.n_cells(), MPI_INT, 0, comm), "MPI_Bcast");

  Extracted part = extract(base, owner, rank_, true);
  std::vector<Key> keys(part.node_source.size());
  for (std::size_t v = 0; v < keys.size(); ++v) {
    keys[v].fill(-1);
    keys[v][0] = part.node_source[v];
  }
  levels_.push_back(make_level(comm, n_ranks_, std::move(part), keys));

  for (int l = replicated_ + 1; l <= n_refinements; ++l) {
    const DistributedLevel& below = levels_.back();
    grid::RefinedMesh refined = grid::refine_uniformly(below.mesh, projector, tet_rule);
    const int per = children_per_cell(below.mesh.cell_type);
    std::vector<int> child_owner(refined.mesh.n_cells());
    for (int c = 0; c < refined.mesh.n_cells(); ++c) child_owner[c] = below.cell_owner[c / per];
    part = extract(refined.mesh, child_owner, rank_, false);
    const grid::NodeMatrix& P = refined.prolongation;
    keys.assign(part.node_source.size(), Key{});
    std::vector<Eigen::Triplet<double, int>> entries;
    for (std::size_t v = 0; v < keys.size(); ++v) {
      const int row = part.node_source[v];
      keys[v].fill(-1);
      int k = 0;
      for (grid::NodeMatrix::InnerIterator it(P, row); it; ++it) {
        if (k == 8) throw std::logic_error("DistributedGridHierarchy: a prolongation row with more than 8 parents");
        keys[v][k++] = below.node_global[it.col()];
        entries.emplace_back(static_cast<int>(v), it.col(), it.value());
      }
      std::sort(keys[v].begin(), keys[v].begin() + k);
    }
    DistributedLevel lev = make_level(comm, n_ranks_, std::move(part), keys);
    lev.prolongation.resize(lev.mesh.n_nodes(), below.mesh.n_nodes());
    lev.prolongation.setFromTriplets(entries.begin(), entries.end());
    levels_.push_back(std::move(lev));
  }
}

void gather_nodal(const DistributedGridHierarchy& h, int level, const std::vector<double>& owned_values, int components,
                  std::vector<double>& values, std::vector<grid::Point>& coordinates) {
  const DistributedLevel& lev = h.level(level);
  if (static_cast<long>(owned_values.size()) != static_cast<long>(lev.n_owned_nodes) * components)
    throw std::invalid_argument("gather_nodal: owned_values is not n_owned_nodes · components long");
  const int n = h.n_ranks();
  std::vector<int> counts(n), displ(n + 1, 0);
  int mine = lev.n_owned_nodes;
  check_mpi(MPI_Gather(&mine, 1, MPI_INT, counts.data(), 1, MPI_INT, 0, h.comm()), "MPI_Gather");
  std::vector<double> xyz;
  for (int v = 0; v < lev.n_owned_nodes; ++v) xyz.insert(xyz.end(), lev.mesh.nodes[v].begin(), lev.mesh.nodes[v].end());
  // Owned ranges are contiguous in rank order, so rank order is global order.
  auto gather = [&](const std::vector<double>& local, int width, std::vector<double>& out) {
    std::vector<int> c(n), d(n + 1, 0);
    for (int r = 0; r < n; ++r) c[r] = counts[r] * width;
    std::partial_sum(c.begin(), c.end(), d.begin() + 1);
    out.assign(h.rank() == 0 ? d.back() : 0, 0.0);
    check_mpi(MPI_Gatherv(local.data(), static_cast<int>(local.size()), MPI_DOUBLE, out.data(), c.data(), d.data(),
                          MPI_DOUBLE, 0, h.comm()),
              "MPI_Gatherv");
  };
  gather(owned_values, components, values);
  std::vector<double> all_xyz;
  gather(xyz, 3, all_xyz);
  coordinates.resize(all_xyz.size() / 3);
  for (std::size_t v = 0; v < coordinates.size(); ++v)
    coordinates[v] = {all_xyz[3 * v], all_xyz[3 * v + 1], all_xyz[3 * v + 2]};
}

}  // namespace cmg::parallel
