#include "parallel/distributed_mortar.hh"

#include <fmt/format.h>

#include <algorithm>
#include <climits>
#include <cmath>
#include <limits>
#include <map>
#include <numeric>
#include <stdexcept>
#include <unordered_set>

#include "parallel/mpi_check.hh"
#include "transfer/mortar_coupling.hh"

namespace cmg::parallel {
namespace {

/// Throws std::runtime_error on every rank if any rank has an error, with
/// the message of the lowest such rank (so no rank is left in a collective).
void agree(const std::string& error, MPI_Comm comm) {
  int rank = 0, size = 1;
  MPI_Comm_rank(comm, &rank);
  MPI_Comm_size(comm, &size);
  int mine = error.empty() ? size : rank, lowest = size;
  check_mpi(MPI_Allreduce(&mine, &lowest, 1, MPI_INT, MPI_MIN, comm), "MPI_Allreduce");
  if (lowest == size) return;
  int length = rank == lowest ? static_cast<int>(error.size()) : 0;
  check_mpi(MPI_Bcast(&length, 1, MPI_INT, lowest, comm), "MPI_Bcast");
  std::string message = rank == lowest ? error : std::string(static_cast<std::size_t>(length), ' ');
  check_mpi(MPI_Bcast(message.data(), length, MPI_CHAR, lowest, comm), "MPI_Bcast");
  throw std::runtime_error(message);
}

/// The surface `name` of a rank's local mesh; empty (no faces) where the
/// rank holds none of its facets. A name the mesh lacks is make_surface's
/// error.
transfer::Surface local_surface(const grid::Mesh& mesh, const std::string& name) {
  const auto it = mesh.boundary_names.find(name);
  if (it != mesh.boundary_names.end() &&
      std::find(mesh.facet_tag.begin(), mesh.facet_tag.end(), it->second) == mesh.facet_tag.end()) {
    transfer::Surface empty;
    empty.dim = mesh.dim;
    empty.face_type = grid::facet_type(mesh.cell_type);
    empty.source = mesh.source + " (" + name + ")";
    return empty;
  }
  return transfer::make_surface(mesh, {name});
}

/// The largest distance of two nodes of one face (the serial coupling's
/// default search distance, transfer/mortar_coupling.cc).
double largest_face_diameter(const transfer::Surface& s) {
  double h = 0.0;
  for (int f = 0; f < s.n_faces(); ++f)
    for (int a = 0; a < s.nodes_per_face(); ++a)
      for (int b = a + 1; b < s.nodes_per_face(); ++b) {
        const grid::Point &p = s.x[s.face_node(f, a)], &q = s.x[s.face_node(f, b)];
        h = std::max(h, std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]));
      }
  return h;
}

using Box = std::array<double, 6>;  // lower x, y, z, upper x, y, z

bool boxes_meet(const Box& a, const Box& b) {
  for (int k = 0; k < 3; ++k)
    if (a[k] > b[3 + k] || b[k] > a[3 + k]) return false;
  return true;
}

/// Sends `records[r]` (doubles) to rank r; returns what all ranks sent here.
std::vector<double> exchange_records(MPI_Comm comm, const std::vector<std::vector<double>>& records) {
  const int n = static_cast<int>(records.size());
  std::vector<int> send_counts(n), recv_counts(n), send_displ(n + 1, 0), recv_displ(n + 1, 0);
  for (int r = 0; r < n; ++r) send_counts[r] = static_cast<int>(records[r].size());
  std::partial_sum(send_counts.begin(), send_counts.end(), send_displ.begin() + 1);
  std::vector<double> send;
  send.reserve(send_displ.back());
  for (const auto& rec : records) send.insert(send.end(), rec.begin(), rec.end());
  check_mpi(MPI_Alltoall(send_counts.data(), 1, MPI_INT, recv_counts.data(), 1, MPI_INT, comm), "MPI_Alltoall");
  std::partial_sum(recv_counts.begin(), recv_counts.end(), recv_displ.begin() + 1);
  std::vector<double> recv(recv_displ.back());
  check_mpi(MPI_Alltoallv(send.data(), send_counts.data(), send_displ.data(), MPI_DOUBLE, recv.data(),
                          recv_counts.data(), recv_displ.data(), MPI_DOUBLE, comm),
            "MPI_Alltoallv");
  return recv;
}

/// The master faces that any rank's contact search may pair with its slave
/// faces, from their owners: a face goes to every rank whose box (`boxes`,
/// all ranks') meets the face's. The surface's node i is global node
/// `global[i]` (ascending); faces sorted by their global nodes, so every
/// rank count builds the same surface.
transfer::Surface gather_master(const DistributedLevel& lev, const transfer::Surface& local,
                                const std::vector<Box>& boxes, MPI_Comm comm, std::vector<long>& global) {
  const int npf = local.nodes_per_face(), n_ranks = static_cast<int>(boxes.size());
  const int width = 4 * npf;  // per face node: global number, x, y, z
  std::vector<std::vector<double>> out(n_ranks);
  for (int f = 0; f < local.n_faces(); ++f) {
    long lowest = std::numeric_limits<long>::max();
    int lowest_local = -1;
    Box b{};
    for (int k = 0; k < 3; ++k) b[k] = std::numeric_limits<double>::infinity(), b[3 + k] = -b[k];
    for (int a = 0; a < npf; ++a) {
      const int v = local.mesh_node[local.face_node(f, a)];
      if (lev.node_global[v] < lowest) lowest = lev.node_global[v], lowest_local = v;
      for (int k = 0; k < 3; ++k)
        b[k] = std::min(b[k], local.x[local.face_node(f, a)][k]),
        b[3 + k] = std::max(b[3 + k], local.x[local.face_node(f, a)][k]);
    }
    if (lowest_local >= lev.n_owned_nodes) continue;  // its owner sends it
    for (int r = 0; r < n_ranks; ++r) {
      if (!boxes_meet(b, boxes[r])) continue;
      for (int a = 0; a < npf; ++a) {
        const int s = local.face_node(f, a);
        out[r].push_back(static_cast<double>(lev.node_global[local.mesh_node[s]]));
        out[r].insert(out[r].end(), local.x[s].begin(), local.x[s].end());
      }
    }
  }
  const std::vector<double> in = exchange_records(comm, out);
  const int n_faces = static_cast<int>(in.size()) / width;
  std::vector<int> order(n_faces);
  std::iota(order.begin(), order.end(), 0);
  auto node_of = [&](int f, int a) { return static_cast<long>(in[static_cast<std::size_t>(f) * width + 4 * a]); };
  std::sort(order.begin(), order.end(), [&](int f, int g) {
    for (int a = 0; a < npf; ++a)
      if (node_of(f, a) != node_of(g, a)) return node_of(f, a) < node_of(g, a);
    return false;
  });
  std::map<long, grid::Point> nodes;
  for (int f = 0; f < n_faces; ++f)
    for (int a = 0; a < npf; ++a) {
      const double* p = &in[static_cast<std::size_t>(f) * width + 4 * a + 1];
      nodes[node_of(f, a)] = {p[0], p[1], p[2]};
    }
  transfer::Surface m;
  m.dim = local.dim;
  m.face_type = local.face_type;
  m.source = local.source;
  global.clear();
  std::map<long, int> index;
  for (const auto& [g, x] : nodes) {
    index[g] = static_cast<int>(global.size());
    m.mesh_node.push_back(static_cast<int>(global.size()));  // surface numbering: global[] holds the nodes
    m.x.push_back(x);
    global.push_back(g);
  }
  for (int f : order) {
    for (int a = 0; a < npf; ++a) m.faces.push_back(index[node_of(f, a)]);
    m.mesh_facet.push_back(-1);
  }
  return m;
}

/// Per slave surface node the longest edge of its faces.
std::vector<double> node_face_sizes(const transfer::Surface& s) {
  std::vector<double> h(s.n_nodes(), 0.0);
  for (int f = 0; f < s.n_faces(); ++f) {
    const double e = transfer::longest_edge(s, f);
    for (int a = 0; a < s.nodes_per_face(); ++a) h[s.face_node(f, a)] = std::max(h[s.face_node(f, a)], e);
  }
  return h;
}

/// Identity plus `sign` E of one pair's rows (owned dofs of `lev`).
Handle<Mat> pair_matrix(const DistributedGridHierarchy& h, const DistributedLevel& lev, int d,
                        const DistributedPairRows& rows, double sign) {
  std::vector<int> row_of(lev.n_owned_nodes, -1);
  for (std::size_t i = 0; i < rows.nodes.size(); ++i) row_of[rows.nodes[i]] = static_cast<int>(i);
  GlobalRows csr;
  std::vector<std::pair<PetscInt, PetscScalar>> row;
  for (int v = 0; v < lev.n_owned_nodes; ++v)
    for (int j = 0; j < d; ++j) {
      row.emplace_back(static_cast<PetscInt>(lev.node_global[v] * d + j), 1.0);
      if (row_of[v] >= 0)
        for (const auto& [g, w] : rows.weights[row_of[v]]) row.emplace_back(static_cast<PetscInt>(g * d + j), sign * w);
      csr.add_row(row);
    }
  const PetscInt n = static_cast<PetscInt>(lev.n_owned_nodes) * d, N = static_cast<PetscInt>(lev.n_global_nodes) * d;
  return make_matrix(h.comm(), n, n, N, N, d, csr);
}

/// The rotation x = R x̃ (or Rᵀ) of the owned nodes' frames.
Handle<Mat> rotation_matrix(const DistributedGridHierarchy& h, const DistributedLevel& lev, int d,
                            const std::vector<double>& frames, bool transposed) {
  GlobalRows csr;
  std::vector<std::pair<PetscInt, PetscScalar>> row;
  for (int v = 0; v < lev.n_owned_nodes; ++v) {
    const double* Q = frames.data() + static_cast<std::size_t>(v) * 9;
    for (int r = 0; r < d; ++r) {
      for (int c = 0; c < d; ++c) {
        const double q = transposed ? Q[3 * c + r] : Q[3 * r + c];
        if (q != 0.0) row.emplace_back(static_cast<PetscInt>(lev.node_global[v] * d + c), q);
      }
      csr.add_row(row);
    }
  }
  const PetscInt n = static_cast<PetscInt>(lev.n_owned_nodes) * d, N = static_cast<PetscInt>(lev.n_global_nodes) * d;
  return make_matrix(h.comm(), n, n, N, N, d, csr);
}

Handle<Mat> product(Mat a, Mat b) {
  Handle<Mat> c;
  CMG_PETSC_CALL(MatMatMult(a, b, MAT_INITIAL_MATRIX, PETSC_DEFAULT, c.out()));
  return c;
}

}  // namespace

DistributedPairRows couple_pair(const DistributedGridHierarchy& h, int level, const contact::PairOptions& pair) {
  const DistributedLevel& lev = h.level(level);
  MPI_Comm comm = h.comm();
  DistributedPairRows out;
  transfer::Surface slave, master;
  std::string error;
  try {
    contact::check_pair_options(pair);
    if (pair.mortar.basis != transfer::MultiplierBasis::dual)
      throw std::runtime_error("the standard multiplier basis is not available in parallel (use the dual basis)");
    slave = local_surface(lev.mesh, pair.slave);
    master = local_surface(lev.mesh, pair.master);
  } catch (const std::exception& e) {
    error = e.what();
  }
  agree(error, comm);

  // The search distance, resolved as the serial coupling does, over all ranks.
  double search = pair.mortar.search_distance;
  if (!(search > 0)) {
    const double mine = largest_face_diameter(slave);
    check_mpi(MPI_Allreduce(&mine, &search, 1, MPI_DOUBLE, MPI_MAX, comm), "MPI_Allreduce");
  }
  out.search_distance = search;
  Box mine{};
  for (int k = 0; k < 3; ++k) mine[k] = std::numeric_limits<double>::infinity(), mine[3 + k] = -mine[k];
  for (const grid::Point& x : slave.x)
    for (int k = 0; k < 3; ++k)
      mine[k] = std::min(mine[k], x[k] - search), mine[3 + k] = std::max(mine[3 + k], x[k] + search);
  std::vector<Box> boxes(h.n_ranks());
  check_mpi(MPI_Allgather(mine.data(), 6, MPI_DOUBLE, boxes.data(), 6, MPI_DOUBLE, comm), "MPI_Allgather");
  std::vector<long> master_global;
  transfer::Surface received = gather_master(lev, master, boxes, comm, master_global);
  out.master_faces_received = received.n_faces();

  double overlap = 0.0;
  try {
    if (slave.n_faces() > 0 && received.n_faces() > 0) {
      transfer::MortarOptions options = pair.mortar;
      options.search_distance = search;
      const transfer::MortarCoupling c(std::move(slave), std::move(received), options);
      const transfer::Surface& s = c.slave();
      const std::vector<double> sizes = node_face_sizes(s);
      std::unordered_set<long> constrained;
      for (int i = 0; i < s.n_nodes(); ++i)
        if (c.has_multiplier()[i]) constrained.insert(lev.node_global[s.mesh_node[i]]);
      for (int i = 0; i < s.n_nodes(); ++i) {
        const int v = s.mesh_node[i];
        if (v >= lev.n_owned_nodes) continue;
        for (transfer::Matrix::InnerIterator it(c.D(), i); it; ++it) overlap += it.value();
        if (!c.has_multiplier()[i]) continue;
        const double dpp = c.d_diagonal()[i];
        std::vector<std::pair<long, double>> w;
        for (transfer::Matrix::InnerIterator it(c.M(), i); it; ++it) {
          const long g = master_global[it.col()];
          if (constrained.count(g))
            throw std::runtime_error(fmt::format(
                "node {} is a constrained slave node and a master node (do the slave and master surfaces share "
                "nodes?)",
                grid::node_label(lev.mesh, v)));
          w.emplace_back(g, it.value() / dpp);
        }
        for (transfer::Matrix::InnerIterator it(c.D(), i); it; ++it)
          if (it.col() != i) w.emplace_back(lev.node_global[s.mesh_node[it.col()]], -it.value() / dpp);
        out.nodes.push_back(v);
        out.normals.push_back(c.normals()[i]);
        out.bound.push_back(c.weighted_gap()[i] / dpp);
        out.area.push_back(dpp);
        out.face_size.push_back(sizes[i]);
        out.weights.push_back(std::move(w));
      }
    }
  } catch (const std::exception& e) {
    error = e.what();
  }
  agree(error, comm);
  check_mpi(MPI_Allreduce(&overlap, &out.overlap_area, 1, MPI_DOUBLE, MPI_SUM, comm), "MPI_Allreduce");
  // Slave surface order is local node order, which is ascending: so are the rows.
  return out;
}

std::vector<contact::PairNodes> gather_pair_nodes(const DistributedGridHierarchy& h, int level,
                                                  const std::vector<contact::PairOptions>& pairs) {
  const DistributedLevel& lev = h.level(level);
  MPI_Comm comm = h.comm();
  std::vector<contact::PairNodes> out;
  for (std::size_t k = 0; k < pairs.size(); ++k) {
    contact::PairNodes pn;
    pn.name = fmt::format("pair {} ({} / {})", k, pairs[k].slave, pairs[k].master);
    for (int side = 0; side < 2; ++side) {
      std::vector<long> owned;
      std::string error;
      try {
        const transfer::Surface s = local_surface(lev.mesh, side == 0 ? pairs[k].slave : pairs[k].master);
        for (int v : s.mesh_node)
          if (v < lev.n_owned_nodes) owned.push_back(lev.node_global[v]);
        if (lev.n_global_nodes > INT_MAX) throw std::runtime_error("more than 2^31 nodes: no pair order");
      } catch (const std::exception& e) {
        error = e.what();
      }
      agree(error, comm);
      const int n = static_cast<int>(owned.size());
      std::vector<int> counts(h.n_ranks()), displ(h.n_ranks() + 1, 0);
      check_mpi(MPI_Allgather(&n, 1, MPI_INT, counts.data(), 1, MPI_INT, comm), "MPI_Allgather");
      std::partial_sum(counts.begin(), counts.end(), displ.begin() + 1);
      std::vector<long> all(displ.back());
      check_mpi(MPI_Allgatherv(owned.data(), n, MPI_LONG, all.data(), counts.data(), displ.data(), MPI_LONG, comm),
                "MPI_Allgatherv");
      std::sort(all.begin(), all.end());
      std::vector<int>& nodes = side == 0 ? pn.slave : pn.master;
      for (long g : all) nodes.push_back(static_cast<int>(g));
    }
    out.push_back(std::move(pn));
  }
  return out;
}

DistributedBasisChange basis_change(const DistributedGridHierarchy& h, int level, int block_size,
                                    const std::vector<const DistributedPairRows*>& rows,
                                    const std::vector<double>& frames) {
  const DistributedLevel& lev = h.level(level);
  const int d = block_size;
  if (!frames.empty() && frames.size() != static_cast<std::size_t>(lev.n_owned_nodes) * 9)
    throw std::invalid_argument("basis_change: not one frame per owned node");
  DistributedBasisChange out;
  // T = T_1 ⋯ T_m R and T⁻¹ = Rᵀ T_m⁻¹ ⋯ T_1⁻¹.
  for (const DistributedPairRows* r : rows) {
    Handle<Mat> t = pair_matrix(h, lev, d, *r, 1.0), ti = pair_matrix(h, lev, d, *r, -1.0);
    out.T = out.T.get() ? product(out.T, t) : std::move(t);
    out.T_inverse = out.T_inverse.get() ? product(ti, out.T_inverse) : std::move(ti);
  }
  if (!frames.empty()) {
    Handle<Mat> r = rotation_matrix(h, lev, d, frames, false), rt = rotation_matrix(h, lev, d, frames, true);
    out.T = out.T.get() ? product(out.T, r) : std::move(r);
    out.T_inverse = out.T_inverse.get() ? product(rt, out.T_inverse) : std::move(rt);
  }
  if (!out.T.get()) {  // no pair, no frame: the identity
    const DistributedPairRows none;
    out.T = pair_matrix(h, lev, d, none, 1.0);
    out.T_inverse = pair_matrix(h, lev, d, none, -1.0);
  }
  return out;
}

void apply_basis_change(const DistributedGridHierarchy& h, int level, DistributedLinearSystem& system,
                        DistributedBasisChange fine, const std::vector<DistributedBasisChange>& glued,
                        const std::vector<std::vector<char>>& glued_slave) {
  if (!system.frames.empty())
    throw std::invalid_argument("apply_basis_change: the frames belong into the change (basis_change)");
  if (glued.size() < static_cast<std::size_t>(level) || glued_slave.size() < static_cast<std::size_t>(level))
    throw std::invalid_argument("apply_basis_change: not one glued change per coarse level");
  Handle<Mat> At;
  CMG_PETSC_CALL(MatPtAP(system.A, fine.T, MAT_INITIAL_MATRIX, 2.0, At.out()));
  system.A = std::move(At);  // the split arrays held the old matrix only
  system.storage = {};
  Handle<Vec> bt;
  CMG_PETSC_CALL(VecDuplicate(system.b, bt.out()));
  CMG_PETSC_CALL(MatMultTranspose(fine.T, system.b, bt));
  system.b = std::move(bt);

  const int d = system.block_size;
  auto prolongations = std::make_shared<std::vector<Handle<Mat>>>(level + 1);
  for (int l = 1; l <= level; ++l) {
    Handle<Mat> P = distributed_prolongation(h, l, d);
    const Mat left = l == level ? fine.T_inverse.get() : glued[l].T_inverse.get();
    if (left) P = product(left, P);
    if (glued[l - 1].T.get()) {
      P = product(P, glued[l - 1].T);
      // The coarse glued slave dofs leave the coarse space (dead columns).
      Handle<Vec> keep;
      CMG_PETSC_CALL(MatCreateVecs(P, keep.out(), nullptr));
      PetscScalar* k = nullptr;
      CMG_PETSC_CALL(VecGetArray(keep, &k));
      for (std::size_t i = 0; i < glued_slave[l - 1].size(); ++i) k[i] = glued_slave[l - 1][i] ? 0.0 : 1.0;
      CMG_PETSC_CALL(VecRestoreArray(keep, &k));
      CMG_PETSC_CALL(MatDiagonalScale(P, nullptr, keep));
    }
    (*prolongations)[l] = std::move(P);
  }
  system.prolongations = std::move(prolongations);
  system.change = std::move(fine.T);
  system.change_inverse = std::move(fine.T_inverse);
}

}  // namespace cmg::parallel
