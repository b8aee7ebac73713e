// The projected Gauß–Seidel smoother of a parallel run: Kornhuber's
// projected (block) Gauß–Seidel, lower ≤ x ≤ upper per dof, on a rank's
// rows, with the couplings across ranks treated by RankCoupling:
//
//  * coloured (the default): the blocks in RankColouredOrder
//    (rank_colouring.hh), so a sweep is exact projected block Gauß–Seidel in
//    one global order. Why it descends: each block step minimises J(x) =
//    ½xᵀAx − bᵀx exactly over that block's box with every other value as it
//    is at that moment (own ones, and ghosts that are new or old exactly as
//    the order says), so J never rises, and the change of a step is
//    ½δᵀD_bδ − r_bᵀδ exactly (r_b the block's residual then). sweep()
//    returns the sum of these over the rank's blocks: summed over the ranks,
//    J's change.
//  * l1: Jacobi across ranks (the ghost values those before the sweep), the
//    diagonal of each row raised by ℓ_i = Σ_{off-rank j} |a_ij| (the ℓ1
//    majorant of DESIGN.md; Baker, Falgout, Kolev & Yang, "Multigrid
//    smoothers for ultraparallel computing", SISC 33 (2011)). Why it
//    descends: let rank p change its dofs by δ_p. Then
//      J(x + δ) − J(x) = Σ_p (½δ_pᵀA_ppδ_p − r_pᵀδ_p) + ½ Σ_{p≠q} δ_pᵀA_pqδ_q,
//    and |δ_i a_ij δ_j| ≤ ½|a_ij|(δ_i² + δ_j²) with the symmetry of A bounds
//    the cross terms by ½ Σ_i ℓ_i δ_i². So J(x + δ) − J(x) ≤ Σ_p m_p(δ_p),
//    m_p(δ) = ½δᵀ(A_pp + L_p)δ − r_pᵀδ, and each rank's sweep is exact
//    blockwise minimisation of its own m_p over the box from δ_p = 0, so
//    m_p(δ_p) ≤ 0. sweep() returns m_p(δ_p), a bound on J's change. One
//    ghost update per sweep (the coloured order: one per colour), but the
//    interface rows are damped: more iterations on more ranks.
//  * hybrid: Jacobi across ranks with the plain diagonal — not a descent in
//    general (comparison only).
//
// With block size d > 1 the dofs of a node are one block, as in the serial
// projected block Gauß–Seidel: each block step is the exact minimiser over
// the node's box (solver::solve_local_box<d> on the d × d diagonal block).
#pragma once

#include <vector>

#include "parallel/local_rows.hh"
#include "parallel/rank_colouring.hh"

namespace cmg::parallel {

enum class SweepOrder { forward, backward };

class ProcessorBlockGaussSeidel {
 public:
  /// A: MATMPIAIJ, symmetric with a positive diagonal (lent: it must outlive
  /// the smoother and keep its values). lower/upper: per owned dof (±inf for
  /// none, lower = upper at fixed dofs). Collective.
  /// block_size: the dofs per node (node-major rows; 1: pointwise).
  ProcessorBlockGaussSeidel(Mat A, std::vector<double> lower, std::vector<double> upper,
                            RankCoupling coupling = RankCoupling::coloured, int block_size = 1);

  /// One sweep on x (feasible; stays feasible) for the right-hand side b.
  /// Returns this rank's share of J's change (coloured: exact; l1: the bound
  /// m_p(δ_p) ≤ 0; summed over the ranks). Collective through the ghost
  /// updates.
  double sweep(Vec x, Vec b, SweepOrder order);

  /// New bounds (per owned dof, lower ≤ upper; not collective).
  void set_bounds(std::vector<double> lower, std::vector<double> upper);
  /// A's values changed (same pattern): the rows and the diagonal blocks again.
  void update_values();

  int n_owned() const { return static_cast<int>(diag_.size()); }

 private:
  void compute_diagonal();
  template <int BS>
  double typed_sweep(Vec x, Vec b, SweepOrder order);
  /// The given blocks (nullptr: all) in order; returns the change.
  template <int BS>
  double sweep_blocks(Vec x, Vec b, const std::vector<int>* blocks, const double* ghosts, SweepOrder order) const;
  template <int BS>
  double block_step(int block, const double* ghosts, const double* b, double* x, bool forward) const;
  Mat A_;
  RankCoupling coupling_;
  int block_size_;
  LocalRows rows_;
  RankColouredOrder order_;
  std::vector<double> diag_;    // a_ii + ℓ_i
  std::vector<double> blocks_;  // per node its d × d block, ℓ_i on the diagonal for l1 (row-major)
  std::vector<double> lower_, upper_;
};

}  // namespace cmg::parallel
