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
// Dofs are visited one at a time (also for block size d > 1: a pointwise
// sweep is a descent as well; the serial smoother's d × d blocks come later).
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
  ProcessorBlockGaussSeidel(Mat A, std::vector<double> lower, std::vector<double> upper, bool l1 = true);

  /// One sweep on x (feasible; stays feasible) for the right-hand side b.
  /// Returns this rank's m_p(δ_p) ≤ 0; their sum over the ranks bounds J's
  /// change (collective only through the ghost update).
  double sweep(Vec x, Vec b, SweepOrder order);

  int n_owned() const { return static_cast<int>(diag_.size()); }

 private:
  LocalRows rows_;
  std::vector<double> diag_;  // a_ii + ℓ_i
  std::vector<double> lower_, upper_;
};

}  // namespace cmg::parallel
