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
/// `sign` E of one pair's rows (owned dofs of `lev`; the other rows empty).
Handle<Mat> pair_matrix(const DistributedGridHierarchy& h, const DistributedLevel& lev, int d,
                        const DistributedPairRows& rows, double sign) {
  std::vector<int> row_of(lev.n_owned_nodes, -1);
  for (std::size_t i = 0; i < rows.nodes.size(); ++i) row_of[rows.nodes[i]] = static_cast<int>(i);
  GlobalRows csr;
  std::vector<std::pair<PetscInt, PetscScalar>> row;
  for (int v = 0; v < lev.n_owned_nodes; ++v)
    for (int j = 0; j < d; ++j) {
      if (row_of[v] >= 0)
        for (const auto& [g, w] : rows.weights[row_of[v]]) row.emplace_back(static_cast<PetscInt>(g * d + j), sign * w);
      csr.add_row(row);
    }
  const PetscInt n = static_cast<PetscInt>(lev.n_owned_nodes) * d, N = static_cast<PetscInt>(lev.n_global_nodes) * d;
  return make_matrix(h.comm(), n, n, N, N, d, csr);
}

/// R − I (or Rᵀ − I) of the owned nodes' frames: rows of rotated nodes only.
Handle<Mat> rotation_change(const DistributedGridHierarchy& h, const DistributedLevel& lev, int d,
                            const std::vector<double>& frames, bool transposed) {
  GlobalRows csr;
  std::vector<std::pair<PetscInt, PetscScalar>> row;
  for (int v = 0; v < lev.n_owned_nodes; ++v) {
    const double* Q = frames.data() + static_cast<std::size_t>(v) * 9;
    bool identity = true;
    for (int r = 0; r < d; ++r)
      for (int c = 0; c < d; ++c) identity = identity && Q[3 * r + c] == (r == c ? 1.0 : 0.0);
    for (int r = 0; r < d; ++r) {
      for (int c = 0; c < d && !identity; ++c) {
        const double q = (transposed ? Q[3 * c + r] : Q[3 * r + c]) - (r == c ? 1.0 : 0.0);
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

/// The owned rows of a MATMPIAIJ read in place: the diagonal block (local
/// columns) and the off-rank block (columns through garray), so that rows
/// can be merged without PETSc's per-row calls (MatGetRow on all rows of a
/// 1e6-dof level cost seconds, and most rows of the changes are empty).
class OwnedRows {
 public:
  explicit OwnedRows(Mat m) {
    CMG_PETSC_CALL(MatMPIAIJGetSeqAIJ(m, &d_, &o_, &garray_));
    PetscBool done = PETSC_FALSE;
    CMG_PETSC_CALL(MatGetRowIJ(d_, 0, PETSC_FALSE, PETSC_FALSE, &n_, &di_, &dj_, &done));
    CMG_PETSC_CALL(MatGetRowIJ(o_, 0, PETSC_FALSE, PETSC_FALSE, &n_, &oi_, &oj_, &done));
    CMG_PETSC_CALL(MatSeqAIJGetArrayRead(d_, &da_));
    CMG_PETSC_CALL(MatSeqAIJGetArrayRead(o_, &oa_));
    PetscInt end = 0;
    CMG_PETSC_CALL(MatGetOwnershipRangeColumn(m, &first_column_, &end));
  }
  ~OwnedRows() {
    PetscBool done = PETSC_FALSE;
    MatSeqAIJRestoreArrayRead(o_, &oa_);
    MatSeqAIJRestoreArrayRead(d_, &da_);
    MatRestoreRowIJ(o_, 0, PETSC_FALSE, PETSC_FALSE, &n_, &oi_, &oj_, &done);
    MatRestoreRowIJ(d_, 0, PETSC_FALSE, PETSC_FALSE, &n_, &di_, &dj_, &done);
  }
  OwnedRows(const OwnedRows&) = delete;
  OwnedRows& operator=(const OwnedRows&) = delete;
  bool empty(PetscInt i) const { return di_[i + 1] == di_[i] && oi_[i + 1] == oi_[i]; }
  std::size_t entries() const { return static_cast<std::size_t>(di_[n_] + oi_[n_]); }
  PetscInt first_column() const { return first_column_; }
  /// Row i's diagonal-block entries (columns local) and off-rank entries
  /// (columns global), each sorted.
  void split(PetscInt i, const PetscInt*& dc, const PetscScalar*& dv, PetscInt& dn, const PetscInt*& oc,
             const PetscScalar*& ov, PetscInt& on) const {
    dc = dj_ + di_[i], dv = da_ + di_[i], dn = di_[i + 1] - di_[i];
    oc = oj_ + oi_[i], ov = oa_ + oi_[i], on = oi_[i + 1] - oi_[i];
  }
  const PetscInt* garray() const { return garray_; }
  /// Row i's entries, global columns.
  void append(PetscInt i, std::vector<std::pair<PetscInt, PetscScalar>>& row) const {
    for (PetscInt k = di_[i]; k < di_[i + 1]; ++k) row.emplace_back(first_column_ + dj_[k], da_[k]);
    for (PetscInt k = oi_[i]; k < oi_[i + 1]; ++k) row.emplace_back(garray_[oj_[k]], oa_[k]);
  }

 private:
  Mat d_ = nullptr, o_ = nullptr;
  const PetscInt* garray_ = nullptr;
  PetscInt n_ = 0, first_column_ = 0;
  const PetscInt *di_ = nullptr, *dj_ = nullptr, *oi_ = nullptr, *oj_ = nullptr;
  const PetscScalar *da_ = nullptr, *oa_ = nullptr;
};

/// a + b (square, same layout; patterns may differ), merged row by row from
/// their arrays (PETSc's MatAXPY with DIFFERENT_NONZERO_PATTERN inserts
/// value by value: 5.8 s for A + G at 1e6 dofs on 1 rank).
Handle<Mat> sum(Mat a, Mat b);

/// Appends the merge of two sorted (column, value) lists, columns through
/// column_of_a / column_of_b, equal columns summed.
template <class ColumnOfA, class ColumnOfB>
void merge_sorted(const PetscInt* ac, const PetscScalar* av, PetscInt an, ColumnOfA&& column_of_a, const PetscInt* bc,
                  const PetscScalar* bv, PetscInt bn, ColumnOfB&& column_of_b, std::vector<PetscInt>& col,
                  std::vector<PetscScalar>& val) {
  PetscInt i = 0, j = 0;
  while (i < an || j < bn) {
    const PetscInt ca = i < an ? column_of_a(ac[i]) : 0, cb = j < bn ? column_of_b(bc[j]) : 0;
    if (j >= bn || (i < an && ca < cb)) {
      col.push_back(ca), val.push_back(av[i++]);
    } else if (i >= an || cb < ca) {
      col.push_back(cb), val.push_back(bv[j++]);
    } else {
      col.push_back(ca), val.push_back(av[i++] + bv[j++]);
    }
  }
}

/// A MATMPIAIJ on split arrays that it owns: PETSc uses them in place
/// (MatCreateMPIAIJWithSplitArrays, no insertion value by value, which costs
/// about a second per 3e6 rows even when they are empty), and a container
/// composed with the matrix frees them with it.
Handle<Mat> split_matrix(MPI_Comm comm, PetscInt n, PetscInt N, DistributedLinearSystem::SplitRows rows) {
  auto* owned = new DistributedLinearSystem::SplitRows(std::move(rows));
  owned->off_column.push_back(0);  // PETSc reads the off-rank arrays at index 0 even when they are empty
  owned->off_value.push_back(0.0);
  Handle<Mat> M;
  CMG_PETSC_CALL(MatCreateMPIAIJWithSplitArrays(comm, n, n, N, N, owned->start.data(), owned->column.data(),
                                                owned->value.data(), owned->off_start.data(), owned->off_column.data(),
                                                owned->off_value.data(), M.out()));
  PetscContainer container = nullptr;
  CMG_PETSC_CALL(PetscContainerCreate(comm, &container));
  CMG_PETSC_CALL(PetscContainerSetPointer(container, owned));
  CMG_PETSC_CALL(PetscContainerSetUserDestroy(container, [](void* p) -> PetscErrorCode {
    delete static_cast<DistributedLinearSystem::SplitRows*>(p);
    return 0;
  }));
  CMG_PETSC_CALL(PetscObjectCompose(reinterpret_cast<PetscObject>(M.get()), "cmg_split_rows",
                                    reinterpret_cast<PetscObject>(container)));
  CMG_PETSC_CALL(PetscContainerDestroy(&container));  // the matrix holds it now
  return M;
}

Handle<Mat> sum(Mat a, Mat b) {
  PetscInt first = 0, end = 0, N = 0, cols = 0, local_cols = 0;
  CMG_PETSC_CALL(MatGetOwnershipRange(a, &first, &end));
  CMG_PETSC_CALL(MatGetSize(a, &N, &cols));
  CMG_PETSC_CALL(MatGetLocalSize(a, nullptr, &local_cols));
  const PetscInt n = end - first;
  MPI_Comm comm = MPI_COMM_NULL;
  CMG_PETSC_CALL(PetscObjectGetComm(reinterpret_cast<PetscObject>(a), &comm));
  if (cols != N || local_cols != n) {  // rectangular (prolongations): through PETSc's CSR preallocation
    PetscInt bs = 1;
    CMG_PETSC_CALL(MatGetBlockSize(a, &bs));
    GlobalRows csr;
    {
      const OwnedRows ra(a), rb(b);
      csr.column.reserve(ra.entries() + rb.entries());
      csr.value.reserve(ra.entries() + rb.entries());
      std::vector<std::pair<PetscInt, PetscScalar>> row;
      for (PetscInt i = 0; i < n; ++i) {
        if (!ra.empty(i)) ra.append(i, row);
        if (!rb.empty(i)) rb.append(i, row);
        csr.add_row(row);
      }
    }
    return make_matrix(comm, n, local_cols, N, cols, static_cast<int>(bs), csr);
  }
  DistributedLinearSystem::SplitRows out;
  {
    const OwnedRows ra(a), rb(b);
    out.start.reserve(n + 1), out.off_start.reserve(n + 1);
    out.start.push_back(0), out.off_start.push_back(0);
    const PetscInt *ga = ra.garray(), *gb = rb.garray();
    auto same = [](PetscInt c) { return c; };
    for (PetscInt i = 0; i < n; ++i) {
      const PetscInt *adc = nullptr, *aoc = nullptr, *bdc = nullptr, *boc = nullptr;
      const PetscScalar *adv = nullptr, *aov = nullptr, *bdv = nullptr, *bov = nullptr;
      PetscInt adn = 0, aon = 0, bdn = 0, bon = 0;
      ra.split(i, adc, adv, adn, aoc, aov, aon);
      rb.split(i, bdc, bdv, bdn, boc, bov, bon);
      merge_sorted(adc, adv, adn, same, bdc, bdv, bdn, same, out.column, out.value);
      merge_sorted(
          aoc, aov, aon, [&](PetscInt c) { return ga[c]; }, boc, bov, bon, [&](PetscInt c) { return gb[c]; },
          out.off_column, out.off_value);
      out.start.push_back(static_cast<PetscInt>(out.column.size()));
      out.off_start.push_back(static_cast<PetscInt>(out.off_column.size()));
    }
  }
  return split_matrix(comm, n, N, std::move(out));
}

/// (I + F)(I + E) − I = F + E + F E: the changed rows stay few, so no
/// product ever touches the identity rows of a whole level.
Handle<Mat> compose(Mat F, Mat E) {
  const Handle<Mat> fe = product(F, E), f_e = sum(F, E);
  return sum(f_e, fe);
}

}  // namespace

DistributedPairRows couple_pair(const DistributedGridHierarchy& h, int level, const contact::PairOptions& pair,
                                const solver::Vector* displacement) {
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
    if (displacement) {
      const int d = lev.mesh.dim;
      if (displacement->size() != static_cast<long>(lev.mesh.n_nodes()) * d)
        throw std::invalid_argument("couple_pair: not dim values per local node in the displacement");
      for (transfer::Surface* s : {&slave, &master})
        for (int i = 0; i < s->n_nodes(); ++i)
          for (int c = 0; c < d; ++c) s->x[i][c] += (*displacement)[static_cast<long>(s->mesh_node[i]) * d + c];
    }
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
      const std::vector<double> sizes = transfer::node_face_sizes(s);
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
  // T = T_1 ⋯ T_m R = I + F and T⁻¹ = Rᵀ T_m⁻¹ ⋯ T_1⁻¹ = I + F⁻, composed as
  // (I + F)(I + E_k) and (I − E_k)(I + F⁻), then R = I + G on the right of T
  // and Rᵀ = I + Gᵀ on the left of T⁻¹.
  const DistributedPairRows none;
  DistributedBasisChange out;
  out.F = pair_matrix(h, lev, d, none, 1.0);
  out.F_inverse = pair_matrix(h, lev, d, none, 1.0);
  for (const DistributedPairRows* r : rows) {
    const Handle<Mat> e = pair_matrix(h, lev, d, *r, 1.0), minus_e = pair_matrix(h, lev, d, *r, -1.0);
    out.F = compose(out.F, e);
    out.F_inverse = compose(minus_e, out.F_inverse);
  }
  if (!frames.empty()) {
    const Handle<Mat> g = rotation_change(h, lev, d, frames, false), gt = rotation_change(h, lev, d, frames, true);
    out.F = compose(out.F, g);
    out.F_inverse = compose(gt, out.F_inverse);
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
  // Ã = (I + F)ᵀ A (I + F) = A + AF + (AF)ᵀ + Fᵀ(AF), A symmetric: the
  // products have rows only near the changed dofs, so only the last sum
  // touches all of A (MatPtAP with T itself took 14 s at 1e6 dofs, 1 rank).
  const Handle<Mat> af = product(system.A, fine.F);
  Handle<Mat> fafa, aft;
  CMG_PETSC_CALL(MatTransposeMatMult(fine.F, af, MAT_INITIAL_MATRIX, PETSC_DEFAULT, fafa.out()));
  CMG_PETSC_CALL(MatTranspose(af, MAT_INITIAL_MATRIX, aft.out()));
  const Handle<Mat> g = sum(sum(af, aft), fafa);
  system.A = sum(system.A, g);
  system.storage = {};  // the old matrix's arrays (it is gone)
  Handle<Vec> bt;
  CMG_PETSC_CALL(VecDuplicate(system.b, bt.out()));
  CMG_PETSC_CALL(MatMultTransposeAdd(fine.F, system.b, system.b, bt));  // b̃ = b + Fᵀb
  system.b = std::move(bt);

  // P̂_l = (I + F⁻_l) P_l (I + F_{l−1}) = P + F⁻P + (P + F⁻P) F.
  const int d = system.block_size;
  auto prolongations = std::make_shared<std::vector<Handle<Mat>>>(level + 1);
  for (int l = 1; l <= level; ++l) {
    Handle<Mat> P = distributed_prolongation(h, l, d);
    const Mat left = l == level ? fine.F_inverse.get() : glued[l].F_inverse.get();
    if (left) P = sum(P, product(left, P));
    if (glued[l - 1].F.get()) {
      P = sum(P, product(P, glued[l - 1].F));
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
  system.change = std::move(fine.F);
  system.change_inverse = std::move(fine.F_inverse);
}

}  // namespace cmg::parallel
