// The mortar coupling of a parallel run (issue "MPI"): the rows of D and M
// of each rank's owned slave nodes, and the basis change of
// transfer/basis_change.hh on distributed rows (DESIGN.md, "The discrete
// problem"; Wohlmuth & Krause, SISC 25, 2003).
//
// Who computes what. The slave owner assembles its rows: each rank builds
// the slave surface of its local mesh (owned cells and two ghost layers),
// which holds every face around its owned slave nodes and every face around
// their neighbours — all that the rows of an owned node depend on: its
// faces' dual bases (built on the faces' covered parts, with the averaged
// normals of the faces' nodes) and, with SurfaceBoundary::remove, whether
// its neighbours lie on the rim. The master faces come from their owners
// (the owner of a face's lowest-numbered node, which has all cells around
// that node): each rank receives the master faces whose box meets its slave
// surface's box widened by the search distance — the only master faces its
// contact search could pair (transfer/contact_search.hh). So no rank holds
// the whole interface. The default search distance (the largest slave face
// diameter) is the maximum over all ranks, as in the serial coupling.
//
// What is not local: with SurfaceBoundary::remove a face with only rim
// nodes goes to the nearest multiplier nodes in the face graph; where those
// lie more than one face away, the owner of such a node may not hold the
// face. That is a corner case of rim strips (tests compare every shipped
// mortar example with the serial solution on 1, 2 and 4 ranks).
//
// The standard (Lagrange) multiplier basis couples all slave nodes of an
// interface through D_SS⁻¹ and is not built here (contactmg-mpi refuses it).
//
// The change. Per pair x = T_k x̃ with T_k = I + E_k, E_k = W ⊗ I_d in the
// rows of the owned constrained slave dofs (W_pk = M_pk / D_pp at master
// nodes, −D_pb / D_pp at removed slave nodes), T_k⁻¹ = I − E_k. The pairs
// compose in their order (contact/mortar_pairs.hh), then the rotations R of
// the constrained nodes' frames: u = S x̃, S = T_1 ⋯ T_m R, and the solver
// sees Ã = Sᵀ A S, b̃ = Sᵀ b and the finest prolongation S⁻¹ P — all formed
// from S − I, which has rows only at the changed dofs.
// Glued pairs are changed on every level ("Coarse levels" in
// transfer/basis_change.hh): P̂_l = G_l⁻¹ P_l G_{l−1} without the columns of
// the coarse glued slave dofs.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "contact/mortar_pairs.hh"
#include "parallel/distributed_system.hh"

namespace cmg::parallel {

/// One pair on one level: the rows of this rank's owned slave nodes that
/// carry a multiplier.
struct DistributedPairRows {
  std::vector<int> nodes;            ///< local node numbers (owned), ascending
  std::vector<grid::Point> normals;  ///< n_p
  std::vector<double> bound;         ///< g̃_p / D_pp: the bound of n_p·ũ_p
  std::vector<double> area;          ///< D_pp
  std::vector<double> face_size;     ///< the longest edge of the slave faces at p
  /// W_p: (global node, weight) per coupled master or removed slave node.
  std::vector<std::vector<std::pair<long, double>>> weights;
  double overlap_area = 0.0;     ///< Σ_pq D_pq over all slave nodes of all ranks
  double search_distance = 0.0;  ///< the one used (the default resolved)
  long master_faces_received = 0;
};

/// The coupling of `pair` on h.level(level), this rank's rows. Collective;
/// an error of any rank (a boundary name the mesh lacks, a failed
/// coupling) is thrown as std::runtime_error on every rank, with the
/// message of the lowest rank that found one. `displacement` (per local
/// node of the level's mesh, dim values each; nullptr: none) moves both
/// surfaces first: the coupling of the deformed configuration x + u.
DistributedPairRows couple_pair(const DistributedGridHierarchy& h, int level, const contact::PairOptions& pair,
                                const solver::Vector* displacement = nullptr);

/// The global node numbers of the slave and master surfaces of each pair on
/// h.level(level), gathered on every rank (for contact::mortar_pair_order).
/// Collective, errors as couple_pair.
std::vector<contact::PairNodes> gather_pair_nodes(const DistributedGridHierarchy& h, int level,
                                                  const std::vector<contact::PairOptions>& pairs);

/// x = T x̃ on h.level(level): T = T_1 ⋯ T_m of `rows` (in that order) times
/// the rotations `frames` (per owned node 9 numbers, row-major Q; empty:
/// none), as T = I + F and T⁻¹ = I + F_inverse — F has rows only at the
/// changed dofs, so nothing of the size of the level is multiplied.
/// Collective.
struct DistributedBasisChange {
  Handle<Mat> F, F_inverse;
};
DistributedBasisChange basis_change(const DistributedGridHierarchy& h, int level, int block_size,
                                    const std::vector<const DistributedPairRows*>& rows,
                                    const std::vector<double>& frames = {});

/// Puts `system` (on h.level(level), nodal basis, no frames) into the
/// coordinates of `fine` (its A, b, change = fine.F, change_inverse =
/// fine.F_inverse and prolongations); `glued[l]` (l < level; T null: none) are the glued pairs'
/// changes of the coarse levels and `glued_slave[l]` their constrained
/// dofs (per owned dof of level l), whose columns the prolongation into
/// level l + 1 loses. Collective.
void apply_basis_change(const DistributedGridHierarchy& h, int level, DistributedLinearSystem& system,
                        DistributedBasisChange fine, const std::vector<DistributedBasisChange>& glued,
                        const std::vector<std::vector<char>>& glued_slave);

}  // namespace cmg::parallel
