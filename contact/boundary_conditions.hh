// Dirichlet and Neumann data on named boundaries (gmsh physical groups of
// facets), and the symmetric elimination of Dirichlet dofs.
//
// Dirichlet values are imposed by nodal interpolation at the nodes of the
// tagged facets. Where boundaries share nodes, the later condition in the
// list wins, component by component. A Dirichlet condition may instead move
// its boundary rigidly (a RigidMotion: a die pressed in and slid, a beam's
// end rotated): every component is then fixed at R(t)(x − c) + c + T(t) − x,
// the displacement of the moved point; linear problems take it at t = 1,
// large-deformation ones at every load t. Neumann data are tractions (elasticity)
// or fluxes k ∂u/∂n (Laplace) integrated on the tagged facets.
//
// Elimination keeps A symmetric positive definite, so that the solvers of
// solver/ apply unchanged: rows and columns of fixed dofs become identity
// rows/columns (the pattern keeps its explicit zeros, so it stays the mesh
// pattern and can be reused), b_free -= A_free,fixed g and b_fixed = g.
#pragma once

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "contact/expression.hh"
#include "contact/rigid_motion.hh"
#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::contact {

struct BoundaryCondition {
  enum class Kind { dirichlet, neumann };
  std::string boundary;  ///< gmsh physical name of the facets
  Kind kind = Kind::dirichlet;
  /// dirichlet: the fixed components and their values (x only: value[0] set,
  /// others empty); neumann: traction components (empty = 0). Scalar problems
  /// use value[0] only.
  std::array<std::optional<Expression>, 3> value;
  /// dirichlet only: the boundary moves rigidly (all components fixed,
  /// `value` must be empty).
  std::optional<RigidMotion> motion{};
};

/// The boundary tag of a physical name; std::runtime_error naming it (and the
/// names the mesh has) if the mesh lacks it.
int boundary_tag(const grid::Mesh& mesh, const std::string& name);

struct DirichletData {
  solver::DofMask fixed;  ///< per dof
  solver::Vector values;  ///< g at fixed dofs, 0 elsewhere (a motion at t = 1)
  /// Per dof: the index in `bcs` of the condition that fixes it, −1 for
  /// none (and for nodes of no cell, fixed at 0).
  std::vector<int> source;
};

/// Fixed dofs and their values from the Dirichlet conditions in `bcs`
/// (Neumann entries are skipped). Nodes that belong to no cell are fixed at
/// 0, since nothing else determines them (a .msh file may carry such nodes).
DirichletData dirichlet_data(const grid::Mesh& mesh, const std::vector<BoundaryCondition>& bcs, int block_size);

/// The displacement of the point x moved by `motion` at load t: component c
/// of R(t)(x − centre) + centre + T(t) − x.
double rigid_displacement(const RigidMotion& motion, const grid::Point& x, double t, int c);

/// b += ∫_Γ t·v over the Neumann conditions in `bcs` (Dirichlet entries skipped).
void add_neumann_load(const grid::Mesh& mesh, const std::vector<BoundaryCondition>& bcs, int block_size,
                      solver::Vector& b);

/// b += ∫ f·v over all cells; f has block_size components (missing ones 0).
void add_volume_load(const grid::Mesh& mesh, const VectorExpression& f, int block_size, solver::Vector& b);

/// Symmetric elimination of the fixed dofs (see top). `b` holds the full load
/// f on entry. Returns the energy offset c with
/// ½uᵀKu − fᵀu = ½xᵀAx − bᵀx + c at x = u (u_fixed = g), namely
/// c = ½gᵀg + ½gᵀK_gg g − f_gᵀg.
/// offset_rows ≥ 0: the returned offset sums the terms of rows < offset_rows
/// only (a parallel run's rank owns its first rows, so the ranks' offsets
/// add up to the whole one); −1: all rows.
double apply_dirichlet(solver::Matrix& A, solver::Vector& b, const solver::DofMask& fixed, const solver::Vector& g,
                       long offset_rows = -1);

}  // namespace cmg::contact
