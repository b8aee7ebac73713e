// Smoothed aggregation: algebraic coarse levels below the coarsest mesh.
//
// Users' coarse meshes resolve the body (graded towards the contact zone,
// 1e4–2e4 dofs in 3D), and a Cholesky factor of such a coarsest matrix is
// expensive to recompute: TNNMG refactorises it whenever the truncation
// changes (5.5 GFlop, 0.28 s, for 16,200 dofs of 3D elasticity — more than
// the whole truncated cycle). Smoothed aggregation (Vaněk, Mandel & Brezina,
// Computing 56 (1996) 179–196) builds prolongations from the matrix alone
// plus its near-null space (the rigid-body modes), so the Galerkin
// hierarchy can go on below the mesh to a coarsest level whose factor is
// cheap. The truncated methods handle these levels like mesh levels: only
// the finest prolongation is truncated, the dirty-row updates run through
// them, and their prolongations need no sign (TNNMG's correction is any
// linear correction; Kornhuber's monotone multigrid, whose obstacle
// restriction needs P ≥ 0, does not use them).
//
// One level: (1) a strength graph on the nodes (blocks of block_size dofs),
// |A_ij|_F ≥ θ (|A_ii|_F |A_jj|_F)^½; (2) aggregates by the three greedy
// passes of Vaněk et al. (whole free neighbourhoods, then attach, then the
// rest); (3) the tentative prolongation: per aggregate, the near-null
// vectors on its dofs orthonormalised (modified Gram–Schmidt, twice), Q
// the columns and R the coarse near-null rows; (4) one damped Jacobi step
// P = (I − ω D⁻¹A) P_t with ω = 4 / (3 ρ(D⁻¹A)), ρ from a few power
// iterations. Masked dofs (fixed, frozen or dead) have zero rows in P.
#pragma once

#include <Eigen/Dense>

#include "solver/types.hh"

namespace cmg::solver {

struct AggregationOptions {
  /// θ of the strength graph (Vaněk et al.'s 0.08; 0: every matrix neighbour
  /// is strong, which makes aggregates too large: 2D Laplace two-grid rate
  /// 0.38 with θ = 0, 0.15 with 0.08).
  double strength_threshold = 0.08;
  /// ω = smoothing_factor / ρ(D⁻¹A) (4/3 minimises the energy of the
  /// smoothed basis for the model problem).
  double smoothing_factor = 4.0 / 3.0;
  int power_iterations = 15;
};

/// One smoothed-aggregation level below A.
struct AggregationLevel {
  Matrix prolongation;        ///< n × n_coarse, n_coarse = aggregates × columns per aggregate
  Eigen::MatrixXd near_null;  ///< the near-null vectors on the coarse dofs (R of each aggregate)
  int aggregates = 0;
};

/// A: symmetric positive (semi)definite, node-major blocks of block_size;
/// near_null: n × k (k ≥ 1, the rigid-body modes or constants; rows at
/// masked dofs are ignored); masked: dofs whose rows of P must vanish.
/// Each aggregate gets k columns rounded up to a multiple of block_size;
/// columns that come out zero (small aggregates, padding) are dead coarse
/// dofs, which the Galerkin hierarchy masks. Throws std::invalid_argument
/// on inconsistent sizes.
AggregationLevel smoothed_aggregation(const Matrix& A, int block_size, const Eigen::MatrixXd& near_null,
                                      const DofMask& masked, const AggregationOptions& options = {});

}  // namespace cmg::solver
