// Lagrange multiplier bases on one slave face, as coefficient matrices A
// with φ_i = Σ_j A_ij N_j (N the face's P1/Q1 shape functions):
//
//  * standard: A = I (φ_i = N_i);
//  * dual (biorthogonal; Wohlmuth, SINUM 38, 2000): ∫_ω φ_i N_j = δ_ij ∫_ω N_i,
//    i.e. A = D_e M_e⁻¹ with D_e = diag ∫_ω N_i, M_e = (∫_ω N_i N_j)
//    (Flemisch & Wohlmuth, 2007, element-wise). On the whole of an affine
//    face this is the closed form (line2: 2N₁−N₂, 2N₂−N₁; tri3:
//    3Nᵢ − Σ_{j≠i} Nⱼ; parallelogram quad4: 4Nᵢ − 2N_{i±1} + N_{i+2}); the
//    mortar coupling builds it on the part ω of the face that the master
//    surface covers, which is Popp, Seitz, Gee & Wall's treatment of
//    partially projecting faces (CMAME 264, 2013): D stays diagonal and
//    positive, and constants are reproduced on ω (Σ_i φ_i = 1). Where ω is
//    a sliver (mass matrix on ω ill-conditioned, rcond < 1e-8) the face
//    falls back to φ_i = N_i with D lumped (D_ii = ∫_ω N_i > 0), so D stays
//    diagonal and positive and Σ_k M_pk = D_pp still holds there, the linear
//    patch test only up to O(|ω|) (MortarStatistics::sliver_faces counts them);
//  * crosspoint / surface-boundary modification (Wohlmuth 2000, sec. 3):
//    nodes on the boundary of the slave surface carry no multiplier; on each
//    face their basis functions are added, in equal parts, to the face's
//    other nodes, so the multiplier space still contains the constants
//    (on a line2 face with one boundary node the interior multiplier
//    becomes φ ≡ 1, Wohlmuth's choice). A face with only boundary nodes
//    (corner triangles of tri3 surfaces, a one-face-wide strip) has no
//    multiplier of its own: the mortar coupling extends the multipliers of
//    the nearest interior nodes (in the face graph; ties share equally)
//    over it as the constant 1 / (number of them), so the multiplier space still
//    contains the constants on every covered face and the face's integral
//    is not lost. That extension is ours, on the idea of the modification
//    itself (move the rim part of the multiplier space to interior nodes so
//    that constants stay in it). D keeps its structure: those faces only
//    add entries in rim columns, the interior part of D stays diagonal.
#pragma once

#include <Eigen/Core>

#include "grid/reference_element.hh"

namespace cmg::transfer {

/// Dense n×n with n ≤ 4 (stack storage).
using LocalMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 4, 4>;
using LocalVector = Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 4, 1>;

/// A = diag(d) M⁻¹ from the local mass matrix M = (∫_ω N_i N_j) and
/// d = (∫_ω N_i). Returns false (A untouched) if M is not positive definite
/// or its reciprocal condition number (Cholesky estimate) is below
/// min_rcond — ω a sliver, on which A would be inaccurate.
bool dual_coefficients(const LocalMatrix& M, const LocalVector& d, LocalMatrix& A, double min_rcond = 1e-14);

/// The closed forms above on a whole affine face (line2, tri3,
/// parallelogram quad4), for checks.
LocalMatrix closed_form_dual_coefficients(grid::Shape s);

/// The surface-boundary modification in place: rows of the local nodes with
/// on_boundary[k] != 0 are added to the other rows in equal parts and set to
/// zero. Returns false (A untouched) if every node is on the boundary.
bool remove_boundary_multipliers(LocalMatrix& A, const char* on_boundary);

}  // namespace cmg::transfer
