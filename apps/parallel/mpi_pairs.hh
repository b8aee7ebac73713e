// The mortar pairs ([[contact.pair]]) of one level of a contactmg-mpi run:
// the couplings on distributed rows (parallel/distributed_mortar.hh), the
// checks contactmg run makes (the pair order, surfaces that never meet,
// Dirichlet data on slave nodes, bodies placed into each other), the
// constraints of the owned slave nodes and the system in their coordinates,
// glued pairs changed on every coarse level.
#pragma once

#include "apps/parallel/mpi_level.hh"

namespace cmg::apps::mpi {

/// Puts p.sys (distributed from `local`, nodal basis) into the pairs'
/// coordinates, fills p.pairs, and adds the pairs' bounds to `lower` /
/// `upper` (local dofs of the level's mesh). Collective; bad input as
/// ReportedInputError on every rank.
void add_mortar_pairs(const RunConfig& cfg, const parallel::DistributedGridHierarchy& h, int level,
                      const contact::LinearSystem& local, LevelProblem& p, solver::Vector& lower,
                      solver::Vector& upper);

}  // namespace cmg::apps::mpi
