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

/// After a solve (x in the level's coordinates): contactmg run's checks that
/// no contact node left unconstrained by the search distance has passed
/// into the rigid obstacle (contact::missed_obstacle_nodes, over the owned
/// nodes) or through a pair's master surface
/// (ContactProblem::check_unconstrained_slave_nodes: the pairs coupled
/// again on the deformed configuration). Collective; a missed node is a
/// ReportedInputError on every rank, printed by the rank holding the
/// deepest one.
void check_unconstrained_contact_nodes(const RunConfig& cfg, const parallel::DistributedGridHierarchy& h,
                                       const LevelProblem& p, Vec x);

}  // namespace cmg::apps::mpi
