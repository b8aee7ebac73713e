// One level of a contactmg-mpi run: the distributed problem of a parameter
// file on one level of the distributed hierarchy (assembly on each rank's
// local mesh, Signorini frames and bounds, obstacle bounds), any of the
// parallel solvers on it, and the figures of the report (energy, contact
// force, communication). Shared by `contactmg-mpi run` (every level, nested
// or not) and `contactmg-mpi compare` (every solver on one level).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "apps/json.hh"
#include "apps/problem_data.hh"
#include "apps/run_config.hh"
#include "apps/xdmf_writer.hh"
#include "contact/signorini.hh"
#include "parallel/communication.hh"
#include "parallel/distributed_system.hh"

namespace cmg::apps::mpi {

/// Bad input, already reported: all ranks throw this after agreeing that
/// some rank found it.
struct ReportedInputError : InputError {
  ReportedInputError() : InputError("") {}
};

/// Collective: throws ReportedInputError on every rank if `message` is set
/// on any. Every rank reads the parameter file and the mesh itself, and some
/// input depends on a rank's nodes, so an error may be any number of ranks'
/// own: the lowest such rank prints it, naming itself unless all ranks
/// found an error (a file missing on some ranks' file system, bounds that
/// cross on some ranks' nodes) — no rank is left waiting in a collective.
void agree_on_input_error(const std::string& message);

double max_over_ranks(double t);

/// The diagonal of the bounding box of all ranks' meshes (the round-off
/// scale of gaps). Collective.
double global_extent(const grid::Mesh& mesh);

/// The solvers contactmg-mpi runs for a problem of this configuration (the
/// names of solver.type; pdas-cholmod factorises with MUMPS in parallel).
std::vector<std::string> parallel_solvers(const RunConfig& c);

/// The problem of `cfg` on h.level(level). Collective.
struct LevelProblem {
  int level = 0;
  parallel::DistributedLinearSystem sys;
  std::optional<contact::SignoriniContact> signorini;
  std::shared_ptr<const contact::Obstacle> obstacle;  ///< the rigid obstacle of `signorini`
  /// The mortar pairs' constraints in their order (owned slave nodes;
  /// apps/parallel/mpi_pairs.hh); the system is then in their coordinates.
  std::vector<contact::SignoriniContact> pairs;
  std::vector<int> pair_keys;          ///< the [[contact.pair]] index of each entry of pairs
  std::vector<double> lower, upper;    ///< per owned dof (constrained problems)
  bool nested_start = false;           ///< the start is the coarser level's solution (the discretization stop)
  double assembly_seconds = 0.0;       ///< slowest rank
  double mortar_seconds = 0.0;         ///< of which the mortar pairs (couplings, basis change; slowest rank)
  long master_faces_received = 0;      ///< by all ranks for their couplings (the pairs' halo)
  double rank_assembly_seconds = 0.0;  ///< this rank
};
LevelProblem assemble_level(const RunConfig& cfg, const ProblemData& data, const parallel::DistributedGridHierarchy& h,
                            int level);

/// The start on the level: P u_coarse (global coordinates, then into the
/// level's frames) or zero, fixed dofs at their values.
parallel::Handle<Vec> start_vector(const parallel::DistributedGridHierarchy& h, const LevelProblem& p,
                                   Vec coarse_solution);

/// One solver's run on the level, x the start on entry and the solution (in
/// the level's frames) on return. `report` gets the solver's figures.
struct SolverOutcome {
  bool converged = false;
  int iterations = 0;
  double setup_seconds = 0.0, solve_seconds = 0.0;            ///< slowest rank
  double rank_setup_seconds = 0.0, rank_solve_seconds = 0.0;  ///< this rank
  parallel::CommunicationCount rank_communication;            ///< this rank's, during the solve
};
SolverOutcome run_solver(const std::string& type, const RunConfig& cfg, const parallel::DistributedGridHierarchy& h,
                         const LevelProblem& p, Vec x, bool quiet, Json& report);

/// The physical energy ½uᵀKu − fᵀu of x (collective).
double physical_energy(const LevelProblem& p, Vec x);

/// Signorini: the force on the body and the nodes on the obstacle, into the
/// report (collective).
void report_contact(const parallel::DistributedGridHierarchy& h, const LevelProblem& p, Vec x, Json& report);

/// x from the level's frames into global coordinates, in place.
void to_global(const LevelProblem& p, Vec x);

/// The solution file's fields of the level, as contactmg run writes them
/// (apps/run_output.hh: displacement or solution, stress and von Mises,
/// material id; contact pressure, gap and active flags with an obstacle, or
/// the active flags of an obstacle problem), computed on the rank's local
/// mesh; x in the level's frames. Collective.
std::vector<Field> output_fields(const ProblemData& data, const parallel::DistributedGridHierarchy& h,
                                 const LevelProblem& p, Vec x);

}  // namespace cmg::apps::mpi
