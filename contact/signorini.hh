// Signorini contact of one linear elastic body with a rigid obstacle, turned
// into the box-constrained form of solver/ (DESIGN.md, "The discrete
// problem" and "Gap and normal for rigid obstacles").
//
// At every node p of the contact boundary the linearised non-penetration
// d(x_p) + ∇d(x_p)·u_p ≥ 0 is the half-space n_p·u_p ≤ g_p with
// n_p = −∇d/|∇d| (pointing into the obstacle) and g_p = d(x_p)/|∇d|. The
// node's local frame Q_p = [n_p, t_1, t_2] is rotated so that n_p is its
// first axis: with u_p = Q_p ũ_p the constraint is the bound ũ_p,0 ≤ g_p.
// Where n_p is a coordinate axis (a plane obstacle parallel to the axes)
// no rotation is needed: the constraint is a bound on that component, and
// the matrix and the prolongation stay untouched.
//
// With x = T x̃ (T block diagonal, orthogonal) the solver sees Ã = TᵀAT,
// b̃ = Tᵀb and the finest prolongation TᵀP. The contact force at p is the
// residual λ̃_p = (b̃ − Ãx̃)_p of the constrained dof (≥ 0 at the solution),
// acting on the body along −n_p; the pressure is λ̃_p / ∫φ_p dΓ.
//
// Nodes with Dirichlet components are only allowed where n_p is a
// coordinate axis of a free component (e.g. a symmetry plane meeting a plane
// obstacle); elsewhere the mix of a fixed dof and a rotated frame is
// rejected with the node named.
#pragma once

#include <array>
#include <functional>
#include <string>
#include <vector>

#include "contact/contact_boundary.hh"
#include "contact/obstacle.hh"
#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::contact {

struct ContactNode {
  int node = -1;
  grid::Point normal{};           ///< n_p = −∇d/|∇d|: the constraint direction
  double gap = 0.0;               ///< g_p = d(x_p)/|∇d|
  double area = 0.0;              ///< ∫φ_p dΓ
  grid::Point outer_normal{};     ///< the body's averaged outer normal
  bool rotated = false;           ///< frame rotated (else: bound on one coordinate)
  int component = 0;              ///< the constrained local component
  double sign = 1.0;              ///< unrotated: constraint sign·u_component ≤ gap
  std::array<double, 9> frame{};  ///< Q row-major: Q[3*r + c], columns = local axes
};

struct SignoriniOptions {
  /// Nodes whose distance to the obstacle exceeds this are left out (they
  /// cannot touch under small deformations). inf: all nodes of the boundary.
  double search_distance = 1e300;
  /// An obstacle that already penetrates the body (g_p < 0) is an error
  /// unless allowed; allowed, the constraint pushes the node out.
  bool allow_initial_penetration = false;
};

class SignoriniContact {
 public:
  /// `fixed` are the Dirichlet dofs of the assembled system. Throws
  /// std::runtime_error for unknown boundary names, an initially
  /// penetrating obstacle (depth and place in the message) unless allowed,
  /// or a Dirichlet/rotation conflict.
  SignoriniContact(const grid::Mesh& mesh, const std::vector<std::string>& contact_boundaries, const Obstacle& obstacle,
                   const solver::DofMask& fixed, int block_size, const SignoriniOptions& options = {});

  /// Constraints given directly, n_p·u_p ≤ gap_p at `nodes` (e.g. the
  /// mortar constraints n_p·ũ_p ≤ g̃_p/D_pp after the basis change of
  /// transfer/basis_change.hh); area_p converts forces to pressures (D_pp
  /// for mortar). Same Dirichlet rules and frames as above. glued = true:
  /// all components of these nodes are held at zero (tied interfaces).
  SignoriniContact(int n_nodes_total, const std::vector<int>& nodes, const std::vector<grid::Point>& normals,
                   const std::vector<double>& gaps, const std::vector<double>& areas, const solver::DofMask& fixed,
                   int block_size, bool glued = false);

  bool glued() const { return glued_; }
  int block_size() const { return d_; }
  const std::vector<ContactNode>& nodes() const { return nodes_; }
  double max_penetration() const { return max_penetration_; }  ///< max(−g_p, 0)
  int deepest_node() const { return deepest_node_; }           ///< where it is reached, −1 if none
  /// The contact-boundary nodes the search distance left out (not fully
  /// fixed) and their ∫φ_p dΓ: checked after a solve (missed_obstacle_nodes).
  const std::vector<int>& outside_nodes() const { return outside_nodes_; }
  const std::vector<double>& outside_areas() const { return outside_areas_; }
  int n_rotated() const;

  /// A ← TᵀAT, b ← Tᵀb in place. Requires the block pattern of contact/
  /// sparsity (all d×d entries of a block present); std::logic_error if the
  /// pattern is not blocked or A, b do not fit the mesh of the contact nodes.
  void rotate_system(solver::Matrix& A, solver::Vector& b) const;
  /// TᵀP for the finest prolongation (P: fine dofs × coarse dofs).
  solver::Matrix rotate_prolongation(const solver::Matrix& P) const;
  /// x̃ = Tᵀx and x = T x̃.
  void to_local(solver::Vector& x) const;
  void to_global(solver::Vector& x) const;
  /// Bounds of the box-constrained problem in local coordinates: fixed dofs
  /// lo = hi = their value, contact dofs bounded by the gap, others ±inf.
  void bounds(const solver::DofMask& fixed, const solver::Vector& fixed_values, solver::Vector& lower,
              solver::Vector& upper) const;
  /// Writes only the bounds of this object's constrained dofs (to combine
  /// several constraint sets, e.g. an obstacle and mortar pairs).
  void add_bounds(solver::Vector& lower, solver::Vector& upper) const;

 private:
  void add_node(ContactNode c, const solver::DofMask& fixed, const grid::Point& x);

  int d_;
  bool glued_ = false;
  std::vector<ContactNode> nodes_;
  std::vector<int> outside_nodes_;
  std::vector<double> outside_areas_;
  double max_penetration_ = 0.0;
  int deepest_node_ = -1;
};

/// Contact quantities of a solution, from the local residual r̃ = b̃ − Ãx̃.
struct ContactSummary {
  int n_contact_nodes = 0;
  int n_active = 0;              ///< nodes with the constraint active (gap closed)
  std::vector<double> pressure;  ///< per contact node, ≥ 0
  std::vector<double> gap;       ///< g_p − n_p·u_p per contact node (≥ 0 when feasible)
  std::vector<char> active;
  grid::Point total_force{0, 0, 0};  ///< Σ force on the body
  double max_pressure = 0.0;
  double contact_area = 0.0;  ///< Σ area of active nodes (length in 2D)
  /// Max distance of an active node from the active nodes' centroid, in the
  /// plane normal to their mean constraint normal (in space if those cancel).
  /// An active-set measure: within about one mesh size of the true radius.
  double contact_radius = 0.0;
  /// Unit mean constraint normal of the active nodes (pointing into the
  /// obstacle or master body; 0 if there are none or they cancel): the
  /// direction whose force component Hertz compares (contact/hertz.hh).
  grid::Point mean_normal{0, 0, 0};
};

/// `x_local`, `residual_local` in local coordinates; `mesh` for positions.
ContactSummary summarize_contact(const SignoriniContact& contact, const grid::Mesh& mesh, const solver::Vector& x_local,
                                 const solver::Vector& residual_local, double active_tolerance);

/// Contact-boundary nodes that carried no constraint (beyond the search
/// distance: SignoriniContact::outside_nodes, or a large-deformation
/// problem's) and lie inside the obstacle after a solve: nothing kept them
/// out, so a search distance shorter than the approach gives a silently
/// wrong solution. `penetration(node)` is the depth inside (d(y)/|∇d| with
/// the sign turned, at the deformed position y); counted by missed_by_search
/// (contact_boundary.hh) with the face size estimated from the node's
/// boundary share, ∫φ_p dΓ ≈ h^(dim−1). Only nodes below `n_checked` are
/// looked at (a rank's owned nodes; −1: all).
struct MissedObstacleNodes {
  long count = 0;
  double depth = 0.0;      ///< the deepest penetration
  double face_size = 0.0;  ///< at the deepest node
  int node = -1;           ///< the deepest node (mesh number), −1 if none
};
MissedObstacleNodes missed_obstacle_nodes(const std::vector<int>& nodes, const std::vector<double>& areas, int dim,
                                          const std::function<double(int)>& penetration, double extent,
                                          long n_checked = -1);
/// −d(y)/|∇d(y)| of a rigid obstacle at the point y (2D: the gradient's z dropped).
double obstacle_penetration(const Obstacle& obstacle, const grid::Point& y, int dim);
/// The error text for such nodes, the deepest at `node` (`x`).
std::string missed_obstacle_nodes_message(long count, double depth, double face_size, long node, const grid::Point& x,
                                          double search_distance);

}  // namespace cmg::contact
