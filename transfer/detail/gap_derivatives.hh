// The gradient and the Hessian of Φ = Σ_p λ_p g̃_p (the multiplier-weighted
// gaps of mortar_coupling.hh, λ fixed) with respect to the coordinates of
// the slave and master nodes: the term of the Hessian of the Lagrangian of
// a large-deformation contact problem that re-evaluating the coupling alone
// leaves out (Popp, Gee & Wall, IJNME 79, 2009 and Popp et al., IJNME 83,
// 2010, "consistent linearisation"; here by forward-mode differentiation
// instead of their hand-derived directional derivatives).
//
// At each integration point the contribution w φ_r λ_r n_r·(Φ(x) − x) is
// differentiated twice exactly in the slave point x(ξ) and the slave area
// element (w ∝ |∂x/∂ξ₁ × ∂x/∂ξ₂|), and in the master face's plane through
// Φ(x) (its position and normal, from the master nodes). Held fixed: the
// integration points' reference coordinates ξ (the segments), the
// multiplier basis φ and the nodal normals n_r and n_h(ξ) = Σ N_a n_a.
//  * The segments: the integrand is continuous across their boundaries, so
//    their motion leaves the gradient exact; in the Hessian it adds the
//    jump of the integrand's derivative across a master edge, where a
//    faceted master surface keeps its curvature. That term is missing: on
//    flat masters it vanishes, on curved ones it is O(1) (test_transfer_
//    mortar: 22–34 % of the second derivative on a cylinder pair).
//  * The multiplier basis is constant on fully covered affine faces.
//  * The normals: at a closed contact Φ(x) − x = α n_h with α = 0, so their
//    first-order change enters only as n_r·δn_h and δn_r·n_h, both zero to
//    first order where n_r = n_h (flat) and O(h·curvature) elsewhere; and
//    the gradient misses them times the gap.
// So the Hessian is exact on a closed flat contact (checked against
// differences of re-evaluated couplings), and on curved ones the part the
// surfaces' stretch and the master faces' rotation give.
#pragma once

#include <Eigen/SparseCore>
#include <array>
#include <vector>

#include "transfer/detail/face_geometry.hh"
#include "transfer/mortar_coupling.hh"
#include "transfer/surface.hh"

namespace cmg::transfer {

/// Φ's derivatives in the coupling's numbering (WeightedGapDerivatives).
/// λ per slave surface node; points with no λ_r φ_r ≠ 0 are skipped, so
/// the cost is that of the contact zone. `normals` are the slave's averaged
/// nodal normals of the same configuration.
WeightedGapDerivatives weighted_gap_derivatives(const Surface& slave, const Surface& master,
                                                const std::vector<grid::Point>& normals,
                                                const std::vector<GapPoint>& points, const std::vector<double>& lambda);

}  // namespace cmg::transfer
