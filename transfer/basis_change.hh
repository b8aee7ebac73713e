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
// D_pp is read from the coupling. The system numbering is the caller's:
// DofLayout names the system node of every slave and master surface node.
//
// Standard (Lagrange) multiplier basis, tied interfaces only: D is the
// slave-surface mass matrix, not diagonal, and the change becomes
//
//   ũ_S = u_S − W u_C,   W = D_SS⁻¹ [M, −D_SB]
//
// (S: slave nodes with a multiplier, C: the master nodes and B, the slave
// nodes without one), so that D_SS u_S + D_SB u_B − M u_M = 0 ⟺ ũ_S = 0
// still holds exactly. D_SS is factorised once (sparse LDLᵀ; sparse LU if
// the crosspoint modification on non-parallelogram faces left it
// unsymmetric) and applied to the columns of [M, −D_SB]. D_SS⁻¹ is dense:
// every row of W couples to every master node of its connected interface,
// with entries decaying geometrically away from the node (about 0.27 per
// mesh layer for P1/Q1), so E, Tᵀ A T and T⁻¹ P get dense interface blocks.
// Entries |W_pk| < 1e-14 are dropped as round-off (the rows of W sum to 1,
// Σ_k M_pk = Σ_q D_pq, so this is relative to the row scale); that keeps
// the constraint and the patch test to ~1e-14 and only pays off on
// interfaces wider than ~25 mesh layers. That is why the dual basis is the
// default, and the only one for contact: with the standard basis the weak
// non-penetration condition n_p·(D u_S − M u_M)_p ≤ g̃_p couples all slave
// nodes and does not decouple into one box per node, so the constructor
// refuses it for Interface::contact. E² = 0, T⁻¹ = I − E and the
// transformations below are the same for both bases.
//
// Coarse levels (tied interfaces; Braess, Dryja & Hackbusch, Computing 63,
// 1999; Wohlmuth & Krause 2003): with the change on the finest level only,
// the coarse spaces keep the plain nodal bases of both bodies, and a coarse
// slave function touching the interface is cut at the fixed fine slave dofs
// (ũ_s = 0): a kink whose energy grows like h_coarse / h_fine, so the
// V-cycle rate grows with the number of levels. The caller
// (apps/constrained_solve.cc) therefore builds the coupling and the change
// T_l on every level l of the hierarchy, transforms each prolongation to
// P̂_l = T_l⁻¹ P_l T_{l−1} (transform_prolongation for the rows,
// transform_prolongation_columns for the columns) and removes the coarse
// slave dofs (the rows of E_{l−1}) from the coarse space by dropping those
// columns of P̂_l: the coarse functions then satisfy the coarse tied
// condition, and the GalerkinHierarchy treats the zero columns as dead
// coarse dofs (solver/hierarchy.hh).
#pragma once

#include <vector>

#include "transfer/mortar_coupling.hh"
#include "transfer/types.hh"

namespace cmg::transfer {

struct DofLayout {
  int n_nodes = 0;               ///< nodes of the whole system
  int block_size = 1;            ///< d: dofs per node (node-major)
  std::vector<int> slave_node;   ///< system node per slave surface node
  std::vector<int> master_node;  ///< system node per master surface node
};

/// Both surfaces from one mesh (system node = mesh node).
DofLayout same_mesh_layout(const MortarCoupling& c, int n_mesh_nodes, int block_size);
/// Two meshes numbered one after the other: slave mesh nodes first, then the
/// master mesh's (system node = n_slave_mesh_nodes + master mesh node).
DofLayout stacked_layout(const MortarCoupling& c, int n_slave_mesh_nodes, int n_master_mesh_nodes, int block_size);

/// What the constraint at the slave nodes will be: the non-penetration
/// inequality (contact) or ũ_p = 0 (tied / glued).
enum class Interface { contact, tied };

class MortarBasisChange {
 public:
  /// Throws std::invalid_argument for the standard basis with
  /// Interface::contact (see top), if the layout's sizes do not fit the
  /// coupling, or if a system node is both a constrained slave node and a
  /// coupled (master / removed) node.
  MortarBasisChange(const MortarCoupling& coupling, const DofLayout& layout, Interface interface = Interface::contact);

  int block_size() const { return d_; }
  /// Stored entries of W (per node pair, before the ⊗ I_d): for the standard
  /// basis, what the dropping of round-off entries kept.
  long coupling_entries() const { return w_entries_; }
  int n_dofs() const { return static_cast<int>(T_.rows()); }
  /// x = T x̃ (n_dofs × n_dofs).
  const Matrix& T() const { return T_; }
  const Matrix& T_inverse() const { return T_inv_; }

  /// Tᵀ A T (A: n_dofs × n_dofs). Keeps full d×d blocks where A has them.
  Matrix transform_matrix(const Matrix& A) const;
  /// T⁻¹ P for the finest prolongation P (n_dofs × coarse dofs).
  Matrix transform_prolongation(const Matrix& P) const;
  /// P T for a prolongation P from this change's level (P's columns,
  /// n_dofs of them) to the next finer one: with a change on both levels the
  /// prolongation becomes T_fine⁻¹ P T_coarse (see "Coarse levels" at the
  /// top).
  Matrix transform_prolongation_columns(const Matrix& P) const;
  /// b̃ = Tᵀ b.
  Vector transform_rhs(const Vector& b) const;
  /// x̃ = T⁻¹ x and x = T x̃.
  Vector to_transformed(const Vector& x) const;
  Vector to_original(const Vector& x_tilde) const;

  /// System nodes of the constrained slave nodes, with their normals n_p
  /// and bounds n_p·ũ_p ≤ g̃_p / D_pp, in slave surface order. Standard
  /// basis: the bound is n_p·(D_SS⁻¹ G)_p (G the weighted gap vectors), the
  /// value of n_p·ũ_p that closes the gap; not a box (tied use only).
  const std::vector<int>& constrained_nodes() const { return nodes_; }
  const std::vector<grid::Point>& constraint_normals() const { return normals_; }
  const std::vector<double>& normal_bound() const { return bound_; }

 private:
  int d_;
  Matrix E_, Et_;  // T = I + E: E in the slave rows only, and its transpose
  long w_entries_ = 0;
  Matrix T_, T_inv_;
  std::vector<int> nodes_;
  std::vector<grid::Point> normals_;
  std::vector<double> bound_;
};

}  // namespace cmg::transfer
