// The mortar pairs of a large-deformation problem (contact/large_deformation.hh)
// on the current configuration: the finite-deformation mortar method of
// Puso & Laursen (CMAME 193, 2004) and Popp, Gee & Wall (IJNME 79, 2009;
// Popp et al., IJNME 83, 2010), as the seed `multibody-contact-monotone-
// multigrid-abstract.txt` asks: "the incorporation of the discrete coupling
// operator into the outer iteration".
//
// Contact pairs: at every state u of the outer loop the slave and master
// surfaces are moved to y = x + u and the whole coupling of transfer/ is
// evaluated there — contact search, projection along the current slave
// normal field, clipping, D, M, the weighted gaps g̃_p = n_p·(Σ M_pk y_k −
// Σ D_pq y_q) and the averaged normals n_p. No pairing is kept from one
// state to the next, so slave nodes that slide onto other master faces, or
// off the master surface, are handled by the re-evaluation (large sliding).
// The constraint of the step δ is linearised at u with D and M frozen and
// along the projection's derivative (MortarCoupling::constraint_directions):
//
//   (c_p / S_p)·(Σ_q D_pq δ_q − Σ_k M_pk δ_k) ≤ g̃_p(u),   S_p = Σ_q D_pq,
//
// c_p = ∫φ_p (n_p·n) m/(n·m) dΓ, n the projection direction and m the
// master face's normal at the projected point: a slave point sliding along
// a master face inclined to n changes its gap, which the frozen direction
// n_p misses (g̃_p's derivative along c_p is exact for rigid translations,
// tests/test_transfer_mortar.cc; c_p = D_pp n_p where the normals match).
// The basis change T(u) of transfer/basis_change.hh (rebuilt at every
// state) turns it into the box ĉ_p·δ̃_p ≤ g̃_p S_p/(D_pp |c_p|) of the nodal
// frame of ĉ_p = c_p/|c_p|. Measured on the ironing example (level 0):
// the linearised gap of a step is off by about 1 % of the step against 10 %
// with n_p frozen, and the run takes 402 outer iterations without a
// rejected step against 552 with 21 (LargeDeformationOptions::
// projection_derivative = false gives the frozen n_p). Its fixed point is
// the constrained minimiser of the energy with g̃_p(u) ≥ 0; the Hessian of
// the Lagrangian lacks Σ_p λ_p ∇²g̃_p, the mortar counterpart of the
// obstacle's curvature term, of relative size about the contact pressure
// over the stiffness (the area change and rotation of the surfaces under
// pressure). Measured: quadratic convergence where the interface does not
// slide (the compression patch tests), linear while it slides under
// pressure (two blocks: about 0.8 per outer step; ironing, p ≈ 0.3 E,
// estimated as the die force over its contact patch: the step norms fall
// by about 0.25 per outer step; Newton around pdas-cholmod takes the same
// outer steps, so it is the model, not the trust region).
// multiplier_hessian() supplies that term (LargeDeformationOptions::
// pair_curvature, off by default): −Σ λ_p ∇²g̃_p from the forward-mode
// second derivatives of the coupling's integration points, λ_p = μ_p s_p
// from the residual, added in the pairs' coordinates without the
// constrained components (their coupling with the surfaces' stretch, the
// follower-pressure terms, is indefinite; the bound fixes them anyway).
// Measured: two hemispheres 1883 → 237 outer iterations, the ironing
// 402 → 296 (level 0), the sliding blocks of the tests 35 → 16; and the
// compressed blocks with the coarse, rim-removed slave made nearly singular
// along the rim's motion — why it is off.
//
// How far that linearisation holds: within one slave or master face width
// h the segments of a slave face change by at most the neighbouring master
// faces, and the frozen M extends the master faces it has by their planes,
// so the linearised gap is off by O(|δ|²/R) on a master of curvature 1/R
// plus O(|δ| · the kink angle) where a node crosses onto the next facet
// (that angle is O(h/R)). A step much longer than h would instead use a
// pairing that no longer exists. So the trust region of the outer loop is
// capped at the mean face size h of the pairs' surfaces
// (LargeDeformationOptions::pair_radius_factor × face_size()), and the
// filter measures the infeasibility θ with the coupling re-evaluated at the
// trial state: a step that would let the bodies pass through each other
// raises θ and is rejected and shrunk.
//
// Glued pairs: the tie holds material points together, D u_s = M u_m in the
// reference coupling (a tied point stays tied to the master point it
// started at), so their coupling and change are those of the reference
// configuration, fixed for the whole run, with the coarse changes of
// add_coarse_glued_changes on every level; the step's bound is the tie's
// current violation −ũ_s (zero once it holds), exact because the tie is
// linear in u.
#pragma once

#include <array>
#include <memory>
#include <string>
#include <vector>

#include "contact/mortar_pairs.hh"
#include "contact/signorini.hh"
#include "grid/grid_hierarchy.hh"
#include "solver/types.hh"
#include "transfer/basis_change.hh"
#include "transfer/surface.hh"

namespace cmg::contact {

/// The pairs linearised at one state: their basis changes and constraints
/// (in the order the changes compose, DESIGN.md), and what the
/// re-evaluation found.
struct PairLinearisation {
  std::vector<int> order;                              ///< pair index of each entry below
  std::vector<transfer::MortarBasisChange> changes;    ///< T_k (glued: the reference one)
  std::vector<SignoriniContact> constraints;           ///< n_p·δ̃_p ≤ g̃_p/D_pp (glued: all components)
  std::vector<std::vector<double>> d_diagonal_sums;    ///< Σ_q D_pq / D_pp per constrained node (force sums)
  std::vector<transfer::MortarStatistics> statistics;  ///< per entry (contact pairs: of this state)
  std::vector<double> overlap_areas;                   ///< per entry: the covered slave area (glued: 0)
  /// s_p per constrained node: the bound is s_p g̃_p (S_p / (D_pp |c_p|)
  /// along c_p, 1 / D_pp along the frozen n_p; glued: 1).
  std::vector<std::vector<double>> gap_scales;
  /// Per entry the contact coupling of this state with its integration
  /// points, if linearise() was asked to keep them (else, and for glued
  /// pairs, null).
  std::vector<std::shared_ptr<const transfer::MortarCoupling>> couplings;
  /// θ = max over the contact pairs' constrained nodes of max(0, −g̃_p/D_pp):
  /// the penetration in the mortar's averaged measure.
  double infeasibility = 0.0;
  int deepest_pair = -1, deepest_node = -1;  ///< where θ is reached (mesh node), −1 if θ = 0
  double seconds = 0.0;                      ///< couplings and basis changes
};

class DeformedMortarPairs {
 public:
  /// Surfaces and the pair order from the mesh of hierarchy.level(level);
  /// glued pairs coupled once (reference configuration). `fixed` are the
  /// Dirichlet dofs: a constrained slave node with one is an error (make
  /// the other side the slave or use SurfaceBoundary::remove). Throws
  /// ProblemDataError (contact_problem.hh's) naming the pair.
  DeformedMortarPairs(const grid::GridHierarchy& hierarchy, int level, std::vector<PairOptions> pairs,
                      const solver::DofMask& fixed);

  bool empty() const { return pairs_.empty(); }
  const std::vector<PairOptions>& pairs() const { return pairs_; }
  std::string pair_name(int k) const;
  /// Mesh nodes of pair k's slave surface (sorted).
  const std::vector<int>& slave_nodes(int k) const { return surfaces_[k][0].mesh_node; }
  /// The largest step the linearisation is trusted for at factor 1 (see top):
  /// the smallest over the contact pairs of the mean face diameter of the
  /// slave and master surfaces in the reference configuration; +∞ without
  /// contact pairs.
  double face_size() const { return face_size_; }

  /// The prolongations (levels 1..L, blocks expanded) with the glued pairs'
  /// coarse changes; the finest one's rows still in the nodal basis.
  const std::vector<solver::Matrix>& prolongations() const { return prolongations_; }

  /// Couplings and changes at the state u (global displacement); the
  /// contact constraints along the projection's derivative c_p, or along
  /// the frozen n_p (see top).
  /// keep_points: the couplings keep their integration points, for
  /// multiplier_hessian().
  PairLinearisation linearise(const solver::Vector& u, bool projection_derivative = true,
                              bool keep_points = false) const;

  /// The multiplier part of the Hessian of the Lagrangian L = E − Σ_p λ_p g̃_p,
  /// −Σ_p λ_p ∇²g̃_p over the contact pairs (mesh dofs, n × n, full d × d
  /// blocks; transfer::MortarCoupling::weighted_gap_derivatives), which the
  /// re-evaluated coupling alone leaves out: how the constraint turns as
  /// the surfaces rotate, stretch and slide under pressure. The multipliers
  /// come from the residual r = t f − ∇E at the state: μ_p = r̃_p·ĉ_p in
  /// the pairs' coordinates (at a solution exactly the multiplier of the
  /// bound ĉ_p·δ̃_p ≤ s_p g̃_p) and λ_p = max(μ_p, 0) s_p, at the constrained
  /// nodes that touch (`active` by mesh node, or a bound ≤ touch_tolerance);
  /// 0 elsewhere. `mu` gets the μ_p used (0 where not touching), per entry
  /// and constrained node. Needs linearise(…, keep_points = true).
  solver::Matrix multiplier_hessian(const PairLinearisation& l, const solver::Vector& residual,
                                    const std::vector<char>& active, double touch_tolerance,
                                    std::vector<std::vector<double>>& mu) const;

  /// The model in the pairs' coordinates: H ← TᵀHT, b ← Tᵀb, the finest
  /// prolongation T⁻¹P, then the nodal frames of the constrained nodes.
  void transform(const PairLinearisation& l, solver::Matrix& H, solver::Vector& b, solver::Matrix* finest) const;
  /// multiplier_hessian()'s K in the pairs' coordinates (as transform()
  /// does it to H, after the Dirichlet dofs' rows and columns are cut),
  /// without the rows and columns of the constrained components ĉ_p·δ̃_p of
  /// the nodes that carry a multiplier (μ_p > 0): only its part on the
  /// tangent space of the touching constraints, the part an SQP step needs
  /// (on that space the bound fixes ĉ_p·δ̃_p). The rest — the coupling of
  /// the normal motion with the surface's stretch (follower-pressure terms)
  /// — is indefinite and would make the model nonconvex (measured on the
  /// ironing: every inner set-up needed a coarse shift of 0.1).
  solver::Matrix transform_multiplier_hessian(const PairLinearisation& l, const solver::Matrix& K,
                                              const std::vector<std::vector<double>>& mu,
                                              const solver::DofMask& fixed) const;
  /// δ from the solver's coordinates back to global ones (inverse of transform()).
  void to_global(const PairLinearisation& l, solver::Vector& delta) const;
  /// The bounds of the constrained dofs for a step from u (contact: the
  /// linearised gap; glued: −ũ_s(u), the tie's current violation), and a
  /// mask of the glued dofs (equalities, not part of a trust region).
  void add_bounds(const PairLinearisation& l, const solver::Vector& u, solver::Vector& lower, solver::Vector& upper,
                  solver::DofMask& equality) const;
  /// The force of the master body on the slave body of each pair, from the
  /// residual r = t f − ∇E in global coordinates at a converged state (see
  /// the definition in large_deformation.cc), and the number of touching
  /// constrained nodes.
  void pair_forces(const PairLinearisation& l, const solver::Vector& residual, double touch_tolerance,
                   std::vector<grid::Point>& force, std::vector<int>& touching) const;

 private:
  const grid::GridHierarchy& hierarchy_;
  int level_;
  int d_;
  std::vector<PairOptions> pairs_;
  std::vector<std::array<transfer::Surface, 2>> surfaces_;  // slave, master in the reference configuration
  std::vector<int> order_;
  std::vector<transfer::MortarBasisChange> glued_changes_;  // per pair in order_ (contact: unused)
  std::vector<int> glued_index_;                            // pair -> index into glued_changes_, −1 for contact
  std::vector<solver::Matrix> prolongations_;
  solver::DofMask fixed_;
  double face_size_;
};

}  // namespace cmg::contact
