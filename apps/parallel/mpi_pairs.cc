#include "apps/parallel/mpi_pairs.hh"

#include <fmt/format.h>
#include <mpi.h>

#include <cmath>
#include <limits>
#include <type_traits>

#include "apps/constrained_solve.hh"
#include "parallel/distributed_mortar.hh"

namespace cmg::apps::mpi {
namespace {

/// `what` of pair k as contactmg run words it: "FILE: [contact.pair[k] …]: pair k (slave / master): what".
std::string pair_message(const RunConfig& cfg, const std::vector<contact::PairOptions>& pairs, int k,
                         const std::string& what) {
  return fmt::format("{}: [{}]: pair {} ({} / {}): {}", cfg.file, cfg.contact.pairs[k].where, k, pairs[k].slave,
                     pairs[k].master, what);
}

/// Runs `f` on every rank; an exception (the same on every rank, or this
/// rank's own) becomes the agreed input error.
template <class F>
auto agreed(const std::string& context, F&& f) {
  std::string bad;
  try {
    if constexpr (std::is_void_v<decltype(f())>) {
      f();
      agree_on_input_error("");
      return;
    } else {
      auto r = f();
      agree_on_input_error("");
      return r;
    }
  } catch (const ReportedInputError&) {
    throw;
  } catch (const std::exception& e) {
    bad = context.empty() ? e.what() : fmt::format("{}{}", context, e.what());
  }
  agree_on_input_error(bad);
  throw ReportedInputError();  // not reached: the error was agreed on
}

/// `message` of rank `root` (empty: none) as the input error of every rank:
/// a check all ranks made together, reported once without a rank count.
void agree_on_message_of(int root, std::string message) {
  int length = static_cast<int>(message.size());
  MPI_Bcast(&length, 1, MPI_INT, root, MPI_COMM_WORLD);
  message.resize(static_cast<std::size_t>(length));
  MPI_Bcast(message.data(), length, MPI_CHAR, root, MPI_COMM_WORLD);
  agree_on_input_error(message);
}

/// contactmg run's check of an initial overlap (contact/contact_problem_pairs.cc):
/// below 1e-6 of the extent nothing; up to half the slave face size a
/// warning (an interference fit); beyond, the bodies are placed into each
/// other. Printed by the rank holding the deepest node.
void check_overlap(const RunConfig& cfg, const std::vector<contact::PairOptions>& pairs, int k,
                   const parallel::DistributedLevel& lev, const parallel::DistributedPairRows& rows,
                   const contact::SignoriniContact& pc, double extent) {
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  struct {
    double depth;
    int rank;
  } mine{pc.max_penetration(), rank}, deepest{0.0, 0};
  MPI_Allreduce(&mine, &deepest, 1, MPI_DOUBLE_INT, MPI_MAXLOC, MPI_COMM_WORLD);
  if (!(deepest.depth > 1e-6 * extent)) return;
  std::string bad;
  if (rank == deepest.rank) {
    const int node = pc.deepest_node();
    const grid::Point& q = lev.mesh.nodes[node];
    double h = 0.0;
    for (std::size_t i = 0; i < rows.nodes.size(); ++i)
      if (rows.nodes[i] == node) h = rows.face_size[i];
    const std::string where = fmt::format("by up to {:.4g}, deepest at slave node {} ({:.6g}, {:.6g}, {:.6g})",
                                          pc.max_penetration(), lev.node_global[node], q[0], q[1], q[2]);
    if (pc.max_penetration() > 0.5 * h)
      bad = pair_message(cfg, pairs, k,
                         fmt::format("the bodies overlap initially {}, more than half the slave face size {:.4g} "
                                     "there: the bodies are placed into each other, not in contact; move them apart",
                                     where, h));
    else
      fmt::print(stderr,
                 "contactmg-mpi: warning: [{}]: the bodies overlap initially {} (an interference fit); the "
                 "constraint pushes them apart\n",
                 cfg.contact.pairs[k].where, where);
  }
  agree_on_message_of(deepest.rank, bad);
}

}  // namespace

void add_mortar_pairs(const RunConfig& cfg, const parallel::DistributedGridHierarchy& h, int level,
                      const contact::LinearSystem& local, LevelProblem& p, solver::Vector& lower,
                      solver::Vector& upper) {
  const double t0 = MPI_Wtime();
  const parallel::DistributedLevel& lev = h.level(level);
  const int d = local.block_size;
  std::vector<contact::PairOptions> pairs;
  for (const PairInput& pin : cfg.contact.pairs) pairs.push_back(pair_options(pin));
  const std::vector<int> order = agreed(cfg.file + ": [contact]: ", [&] {
    return contact::mortar_pair_order(parallel::gather_pair_nodes(h, level, pairs),
                                      static_cast<int>(lev.n_global_nodes));
  });

  // The finest level: every pair, constraints and frames.
  const double extent = global_extent(lev.mesh);
  std::vector<parallel::DistributedPairRows> rows;
  rows.reserve(order.size());
  for (int k : order) {
    rows.push_back(agreed("", [&] {
      try {
        return parallel::couple_pair(h, level, pairs[k]);
      } catch (const std::exception& e) {
        throw std::runtime_error(pair_message(cfg, pairs, k, e.what()));
      }
    }));
    const parallel::DistributedPairRows& r = rows.back();
    if (!pairs[k].glued)
      agreed("", [&] {
        try {
          contact::check_pair_meets(pairs[k], r.overlap_area);
        } catch (const std::exception& e) {
          throw std::runtime_error(pair_message(cfg, pairs, k, e.what()));
        }
      });
    agreed("", [&] {
      try {
        contact::check_slave_nodes_free(pairs[k], r.nodes, local.fixed, d);
        p.pairs.emplace_back(lev.mesh.n_nodes(), r.nodes, r.normals, r.bound, r.area, local.fixed, d, pairs[k].glued);
        p.pair_keys.push_back(k);
      } catch (const std::exception& e) {
        throw std::runtime_error(pair_message(cfg, pairs, k, e.what()));
      }
    });
    if (!pairs[k].glued) check_overlap(cfg, pairs, k, lev, r, p.pairs.back(), extent);
  }
  // u = T_1 ⋯ T_m R x̃: the rotations after all changes (as ContactProblem).
  // Frames on every rank if on any (the rotation is a collective matrix).
  int rotated = 0, any_rotated = 0;
  for (const contact::SignoriniContact& pc : p.pairs) rotated = rotated || pc.n_rotated() > 0;
  MPI_Allreduce(&rotated, &any_rotated, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
  std::vector<double> frames;
  if (any_rotated) {
    frames.assign(static_cast<std::size_t>(lev.n_owned_nodes) * 9, 0.0);
    for (int v = 0; v < lev.n_owned_nodes; ++v)
      for (int a = 0; a < 3; ++a) frames[static_cast<std::size_t>(v) * 9 + 4 * a] = 1.0;
    for (const contact::SignoriniContact& pc : p.pairs)
      for (const contact::ContactNode& c : pc.nodes())
        if (c.rotated) std::copy(c.frame.begin(), c.frame.end(), frames.begin() + static_cast<long>(c.node) * 9);
  }
  std::vector<const parallel::DistributedPairRows*> fine;
  for (const auto& r : rows) fine.push_back(&r);
  parallel::DistributedBasisChange change = parallel::basis_change(h, level, d, fine, frames);

  // Glued pairs on the coarse levels: a level whose coupling fails keeps the
  // nodal basis, with a warning (as contactmg run).
  std::vector<parallel::DistributedBasisChange> glued(level);
  std::vector<std::vector<char>> glued_slave(level);
  for (int l = level - 1; l >= 0; --l) {
    std::vector<parallel::DistributedPairRows> coarse;
    try {
      for (int k : order)
        if (pairs[k].glued) {
          parallel::DistributedPairRows r = parallel::couple_pair(h, l, pairs[k]);  // throws on every rank alike
          if (r.overlap_area > 0) coarse.push_back(std::move(r));
        }
    } catch (const std::exception& e) {
      if (h.rank() == 0)
        fmt::print(stderr,
                   "contactmg-mpi: warning: [contact]: no mortar basis change on coarse level {} ({}); that level "
                   "keeps the nodal basis\n",
                   l, e.what());
      coarse.clear();
    }
    if (coarse.empty()) continue;
    std::vector<const parallel::DistributedPairRows*> ptrs;
    glued_slave[l].assign(static_cast<std::size_t>(h.level(l).n_owned_nodes) * d, 0);
    for (const auto& r : coarse) {
      ptrs.push_back(&r);
      for (int v : r.nodes)
        for (int c = 0; c < d; ++c) glued_slave[l][static_cast<std::size_t>(v) * d + c] = 1;
    }
    glued[l] = parallel::basis_change(h, l, d, ptrs);
  }
  parallel::apply_basis_change(h, level, p.sys, std::move(change), glued, glued_slave);

  const long n = static_cast<long>(lev.mesh.n_nodes()) * d;
  constexpr double inf = std::numeric_limits<double>::infinity();
  lower.setConstant(n, -inf);
  upper.setConstant(n, inf);
  for (long i = 0; i < n; ++i)
    if (local.fixed[i]) lower[i] = upper[i] = local.dirichlet_values[i];
  for (const contact::SignoriniContact& pc : p.pairs) pc.add_bounds(lower, upper);
  p.mortar_seconds = max_over_ranks(MPI_Wtime() - t0);
  long received = 0;
  for (const auto& r : rows) received += r.master_faces_received;
  MPI_Allreduce(&received, &p.master_faces_received, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
}

void check_unconstrained_contact_nodes(const RunConfig& cfg, const parallel::DistributedGridHierarchy& h,
                                       const LevelProblem& p, Vec x) {
  bool contact_pairs = false;
  for (const contact::SignoriniContact& pc : p.pairs) contact_pairs = contact_pairs || !pc.glued();
  if (!contact_pairs && !p.signorini) return;
  const parallel::DistributedLevel& lev = h.level(p.level);
  const int d = p.sys.block_size;
  if (d != lev.mesh.dim) return;
  parallel::Handle<Vec> u;
  CMG_PETSC_CALL(VecDuplicate(x, u.out()));
  CMG_PETSC_CALL(VecCopy(x, u));
  to_global(p, u);
  const solver::Vector ul = parallel::local_values(lev, d, u);
  const double extent = global_extent(lev.mesh);
  int rank = 0;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  struct {
    double depth;
    int rank;
  } mine{0.0, rank}, deepest{0.0, 0};
  if (p.signorini) {
    const contact::MissedObstacleNodes missed = contact::missed_obstacle_nodes(
        p.signorini->outside_nodes(), p.signorini->outside_areas(), lev.mesh.dim,
        [&](int v) {
          grid::Point y = lev.mesh.nodes[v];
          for (int k = 0; k < d; ++k) y[k] += ul[static_cast<long>(d) * v + k];
          return contact::obstacle_penetration(*p.obstacle, y, lev.mesh.dim);
        },
        extent, lev.n_owned_nodes);
    long all_missed = 0;
    MPI_Allreduce(&missed.count, &all_missed, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    if (all_missed > 0) {
      mine.depth = missed.depth;
      MPI_Allreduce(&mine, &deepest, 1, MPI_DOUBLE_INT, MPI_MAXLOC, MPI_COMM_WORLD);
      std::string bad;
      if (rank == deepest.rank)
        bad = fmt::format("{}: [contact]: {}", cfg.file,
                          contact::missed_obstacle_nodes_message(
                              all_missed, missed.depth, missed.face_size, lev.node_global[missed.node],
                              lev.mesh.nodes[missed.node], cfg.contact.search_distance));
      agree_on_message_of(deepest.rank, bad);
    }
  }
  if (!contact_pairs) return;
  std::vector<contact::PairOptions> pairs;
  for (const PairInput& pin : cfg.contact.pairs) pairs.push_back(pair_options(pin));
  for (std::size_t i = 0; i < p.pairs.size(); ++i) {
    if (p.pairs[i].glued()) continue;
    const int k = p.pair_keys[i];
    std::vector<char> constrained(lev.mesh.n_nodes(), 0);
    for (const contact::ContactNode& c : p.pairs[i].nodes()) constrained[c.node] = 1;
    // couple_pair throws on every rank alike; a deformed configuration the
    // coupling rejects leaves nothing to check against (as contactmg run).
    parallel::DistributedPairRows deformed;
    try {
      deformed = parallel::couple_pair(h, p.level, pairs[k], &ul);
    } catch (const std::exception&) {
      continue;
    }
    long missed = 0;
    mine.depth = 0.0;
    int node = -1;
    double h_node = 0.0;
    for (std::size_t j = 0; j < deformed.nodes.size(); ++j) {
      const int v = deformed.nodes[j];
      const double penetration = -deformed.bound[j];
      if (constrained[v] || !contact::missed_by_search(penetration, deformed.face_size[j], extent)) continue;
      ++missed;
      if (penetration > mine.depth) mine.depth = penetration, node = v, h_node = deformed.face_size[j];
    }
    long all_missed = 0;
    MPI_Allreduce(&missed, &all_missed, 1, MPI_LONG, MPI_SUM, MPI_COMM_WORLD);
    if (all_missed == 0) continue;
    MPI_Allreduce(&mine, &deepest, 1, MPI_DOUBLE_INT, MPI_MAXLOC, MPI_COMM_WORLD);
    std::string bad;
    if (rank == deepest.rank) {
      bad = pair_message(cfg, pairs, k,
                         contact::missed_slave_nodes_message(all_missed, mine.depth, h_node, lev.node_global[node],
                                                             lev.mesh.nodes[node], deformed.search_distance));
    }
    agree_on_message_of(deepest.rank, bad);
  }
}

}  // namespace cmg::apps::mpi
