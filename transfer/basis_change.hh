// The local basis change that turns the mortar non-penetration condition
// into a box constraint (DESIGN.md, "The discrete problem"; Wohlmuth &
// Krause, SISC 25, 2003): at each slave node p with a multiplier
//
//   ũ_p = u_p − Σ_k W_pk u_k,   W_pk = M_pk / D_pp  (k master nodes),
//                               W_pb = −D_pb / D_pp (b slave nodes without a
//                               multiplier, SurfaceBoundary::remove),
//
// so that n_p·(Σ_q D_pq u_q − Σ_k M_pk u_k) ≤ g̃_p reads n_p·ũ_p ≤ g̃_p / D_pp;
// all other dofs stay. Per dof block (block size d) W acts as W_pk·I_d.
// With E = W ⊗ I_d (rows: slave nodes with a multiplier; columns: master
// nodes and removed slave nodes, never a row) E² = 0, hence
//
//   x = T x̃ with T = I + E,   T⁻¹ = I − E,
//
// the solver sees Ã = TᵀAT, b̃ = Tᵀb and the finest prolongation T⁻¹P.
// The rotation into the normal frame (n_p first axis) is not part of T: the
// caller composes it (contact/ has it for the obstacle case); normal_bound()
// gives the bound of n_p·ũ_p. Glued interfaces fix ũ_p = 0 instead.
//
// Requires the dual basis (D diagonal on the multiplier rows); D_pp is read
// from the coupling. The system numbering is the caller's: DofLayout names
// the system node of every slave and master surface node.
#pragma once

#include <vector>

#include "transfer/mortar_coupling.hh"
#include "transfer/types.hh"

namespace cmg::transfer {

struct DofLayout {
  int n_nodes = 0;                ///< nodes of the whole system
  int block_size = 1;             ///< d: dofs per node (node-major)
  std::vector<int> slave_node;    ///< system node per slave surface node
  std::vector<int> master_node;   ///< system node per master surface node
};

/// Both surfaces from one mesh (system node = mesh node).
DofLayout same_mesh_layout(const MortarCoupling& c, int n_mesh_nodes, int block_size);
/// Two meshes numbered one after the other: slave mesh nodes first, then the
/// master mesh's (system node = n_slave_mesh_nodes + master mesh node).
DofLayout stacked_layout(const MortarCoupling& c, int n_slave_mesh_nodes, int n_master_mesh_nodes,
                         int block_size);

class MortarBasisChange {
 public:
  /// Throws std::invalid_argument if the coupling uses the standard basis,
  /// if the layout's sizes do not fit the coupling, or if a system node is
  /// both a constrained slave node and a coupled (master / removed) node.
  MortarBasisChange(const MortarCoupling& coupling, const DofLayout& layout);

  int block_size() const { return d_; }
  int n_dofs() const { return static_cast<int>(T_.rows()); }
  /// x = T x̃ (n_dofs × n_dofs).
  const Matrix& T() const { return T_; }
  const Matrix& T_inverse() const { return T_inv_; }

  /// Tᵀ A T (A: n_dofs × n_dofs). Keeps full d×d blocks where A has them.
  Matrix transform_matrix(const Matrix& A) const;
  /// T⁻¹ P for the finest prolongation P (n_dofs × coarse dofs).
  Matrix transform_prolongation(const Matrix& P) const;
  /// b̃ = Tᵀ b.
  Vector transform_rhs(const Vector& b) const;
  /// x̃ = T⁻¹ x and x = T x̃.
  Vector to_transformed(const Vector& x) const;
  Vector to_original(const Vector& x_tilde) const;

  /// System nodes of the constrained slave nodes, with their normals n_p
  /// and bounds n_p·ũ_p ≤ g̃_p / D_pp, in slave surface order.
  const std::vector<int>& constrained_nodes() const { return nodes_; }
  const std::vector<grid::Point>& constraint_normals() const { return normals_; }
  const std::vector<double>& normal_bound() const { return bound_; }

 private:
  int d_;
  Matrix E_, Et_;  // T = I + E: E in the slave rows only, and its transpose
  Matrix T_, T_inv_;
  std::vector<int> nodes_;
  std::vector<grid::Point> normals_;
  std::vector<double> bound_;
};

}  // namespace cmg::transfer
