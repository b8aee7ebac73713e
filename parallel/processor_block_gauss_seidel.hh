// The projected Gauß–Seidel smoother of a parallel run: exact Gauß–Seidel
// inside each rank, Jacobi across ranks (the ghost values are those before
// the sweep), made an energy descent by the ℓ1 majorant of DESIGN.md —
// the diagonal of each row is raised by the sum of |a_ij| over its off-rank
// columns. Projection onto lower ≤ x ≤ upper per dof (Kornhuber's projected
// Gauß–Seidel; in the parallel form of Baker, Falgout, Kolev & Yang, "Multigrid
// smoothers for ultraparallel computing", SISC 33 (2011), the ℓ1 variant).
//
// Why it descends. Let J(x) = ½xᵀAx − bᵀx, r = b − Ax, and let rank p change
// its dofs by δ_p. Then
//   J(x + δ) − J(x) = Σ_p (½δ_pᵀA_ppδ_p − r_pᵀδ_p) + ½ Σ_{p≠q} δ_pᵀA_pqδ_q,
// and |δ_i a_ij δ_j| ≤ ½|a_ij|(δ_i² + δ_j²) with the symmetry of A bounds the
// cross terms by ½ Σ_i ℓ_i δ_i², ℓ_i = Σ_{j off-rank} |a_ij|. So
//   J(x + δ) − J(x) ≤ Σ_p m_p(δ_p),  m_p(δ) = ½δᵀ(A_pp + L_p)δ − r_pᵀδ,
// and each rank's sweep is exact coordinate-wise minimisation of its own m_p
// over the box from δ_p = 0, so m_p(δ_p) ≤ 0: the energy cannot rise,
// whatever the partition, with one ghost update per sweep and no other
// communication. sweep() returns the rank's m_p(δ_p), so that a caller (the
// tests) can sum them and check J's decrease against the sum; TNNMG's sweeps
// do not pay for that reduction.
//
// With block size d > 1 the dofs of a node are one block, as in the serial
// projected block Gauß–Seidel: each block step is the exact minimiser of m_p
// over the node's box (solver::solve_local_box<d> on the d × d diagonal
// block with ℓ_i added to its diagonal), so the argument above holds block
// by block. Measured against the pointwise sweep: TNNMG and monotone
// multigrid on 3D elasticity need fewer iterations, as the serial smoother
// found.
#pragma once

#include <vector>

#include "parallel/local_rows.hh"

namespace cmg::parallel {

enum class SweepOrder { forward, backward };

class ProcessorBlockGaussSeidel {
 public:
  /// A: MATMPIAIJ, symmetric with a positive diagonal (lent: it must outlive
  /// the smoother and keep its values). lower/upper: per owned dof (±inf for
  /// none, lower = upper at fixed dofs). l1 = false gives the plain hybrid
  /// sweep (diagonal a_ii), which is not a descent in general: for
  /// comparison only. Collective.
  /// block_size: the dofs per node (node-major rows; 1: pointwise).
  ProcessorBlockGaussSeidel(Mat A, std::vector<double> lower, std::vector<double> upper, bool l1 = true,
                            int block_size = 1);

  /// One sweep on x (feasible; stays feasible) for the right-hand side b.
  /// Returns this rank's m_p(δ_p) ≤ 0; their sum over the ranks bounds J's
  /// change (collective only through the ghost update).
  double sweep(Vec x, Vec b, SweepOrder order);

  /// New bounds (per owned dof, lower ≤ upper; not collective).
  void set_bounds(std::vector<double> lower, std::vector<double> upper);
  /// A's values changed (same pattern): the rows and the ℓ1 diagonal again.
  void update_values();

  int n_owned() const { return static_cast<int>(diag_.size()); }

 private:
  void compute_diagonal();
  template <int BS>
  double block_sweep(const double* ghosts, const double* b, double* x, SweepOrder order) const;
  Mat A_;
  bool l1_;
  int block_size_;
  LocalRows rows_;
  std::vector<double> diag_;    // a_ii + ℓ_i
  std::vector<double> blocks_;  // block size > 1: per node its d × d block, ℓ_i on the diagonal (row-major)
  std::vector<double> lower_, upper_;
};

}  // namespace cmg::parallel
