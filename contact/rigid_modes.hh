// Rigid-body modes and the check that Dirichlet data remove them.
//
// Without that, A is only semidefinite: CHOLMOD fails or, worse, an
// iterative solver drifts. The check is cheap: the modes (constants for a
// scalar problem; 2 translations and 1 rotation in 2D; 3 + 3 in 3D) are
// restricted to the fixed dofs, and the rank of their m×m Gram matrix
// (m ≤ 6) is the number of modes the Dirichlet data fix. Coordinates are
// centred at and scaled by the fixed nodes, so the rank test (eigenvalues
// above 1e-10 of the largest) is independent of units and position; it only
// becomes ill-conditioned for fixed sets that are nearly collinear (thickness
// / length ~ 1e-5).
#pragma once

#include <Eigen/Core>
#include <utility>
#include <vector>

#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::contact {

/// Number of rigid modes for the block size: 1 for scalar problems, 3 (2D) or 6 (3D).
int n_rigid_modes(const grid::Mesh& mesh, int block_size);

/// The rigid modes as columns (n_dofs × n_rigid_modes), rotations about the
/// mesh's bounding-box centre. For tests and for near-kernel-aware solvers.
Eigen::MatrixXd rigid_modes(const grid::Mesh& mesh, int block_size);

/// How many independent rigid modes the fixed dofs remove (0..n_rigid_modes).
int n_fixed_rigid_modes(const grid::Mesh& mesh, const solver::DofMask& fixed, int block_size);

/// Throws std::runtime_error ("the problem is floating: the Dirichlet data do
/// not fix the rigid body motions (k of 6 fixed)") unless all modes are fixed.
/// A mesh of several bodies (mesh.bodies) is checked body by body — one
/// clamped body does not hold another — except that bodies joined by glued
/// interfaces (`glued`: pairs of body indices) are one rigid unit. Contact
/// (frictionless) does not count: a body held by contact alone can slide,
/// and the message says which body it is.
void check_rigid_modes_fixed(const grid::Mesh& mesh, const solver::DofMask& fixed, int block_size,
                             const std::vector<std::pair<int, int>>& glued = {});

}  // namespace cmg::contact
