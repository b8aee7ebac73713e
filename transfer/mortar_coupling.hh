// The mortar coupling between a slave and a master surface: the matrices D
// and M of the discrete L²-projection, the weighted gaps and the averaged
// slave normals of Wohlmuth & Krause's two-body contact (DESIGN.md, "The
// discrete problem" and "Mortar transfer"):
//
//   D_pq = ∫ φ_p N_q dΓ,   M_pk = ∫ φ_p (N_k ∘ Φ) dΓ,
//   g̃_p = n_p · ∫ φ_p (Φ(x) − x) dΓ,
//
// on the slave surface, with φ_p the multiplier basis (standard or dual,
// transfer/detail/dual_basis.hh), N_q / N_k the slave / master shape functions and
// Φ the projection of a slave point x onto the master surface along the
// continuous slave normal field n_h = Σ N_j n_j. The non-penetration
// condition at a slave node p is then n_p·(Σ_q D_pq u_q − Σ_k M_pk u_k) ≤ g̃_p,
// and g̃_p = n_p·(Σ_k M_pk x_k − Σ_q D_pq x_q) exactly (x the coordinates).
//
// Algorithm (segment-based integration; Puso & Laursen, CMAME 193, 2004;
// Popp, Gee & Wall, IJNME 79, 2009 (2D), Popp et al., IJNME 83, 2010 (3D)):
// 1. candidate pairs from a bounding-box search (contact_search.hh);
// 2. per slave face: the auxiliary plane through its centre, normal to the
//    face there; the slave face is projected into it orthogonally, each
//    candidate master face by projecting its vertices onto the slave face
//    along the slave normal field, then into the plane;
// 3. the two polygons are intersected (polygon_clipping.hh), the
//    intersection triangulated, and on each triangle a Gauss rule of
//    `quadrature_order` is mapped back to the (possibly warped) slave face
//    (along the plane normal; weight × dΓ/dA) and on to the master face
//    (along n_h) — in 2D the same with intervals on the slave line;
// 4. the multiplier basis of the face is built from those integration points
//    (dual: biorthogonal on the covered part), and D, M, g̃ assembled.
// Because D, M, g̃ and the dual basis come from the same integration points,
// Σ_k M_pk = Σ_q D_pq (= D_pp for the dual basis) and the gap identity hold
// to round-off on any geometry (the gap identity not on sliver faces,
// dual_basis.hh). On flat interfaces the segments also tile the overlap
// exactly, so Σ D = overlap area and the patch test M·u_m = D·u_s (u linear)
// hold to round-off for any quadrature order and any (non-affine) faces; on
// curved interfaces the straight edges of the projected master polygons
// and the faceted surfaces cost O(h²).
//
// Limitations: first-order faces only (line2, tri3, quad4); one surface
// pair (several bodies: one coupling per pair, with disjoint slave sets);
// the coupling is a snapshot of the coordinates in the Surfaces (rebuild it
// for a new configuration, no linearisation w.r.t. the geometry).
#pragma once

#include <array>
#include <string>
#include <vector>

#include "grid/mesh.hh"
#include "transfer/surface.hh"
#include "transfer/types.hh"

namespace cmg::transfer {

enum class MultiplierBasis { standard, dual };

/// What happens at nodes on the boundary of the slave surface.
enum class SurfaceBoundary {
  /// Every slave node keeps its multiplier (contact: the constraint is also
  /// imposed at the rim of the contact surface). With the dual basis built
  /// on the covered part of each face, D_pp > 0 wherever a node is covered.
  keep,
  /// Wohlmuth's crosspoint modification (dual_basis.hh): no multiplier at
  /// surface boundary nodes; D gets entries D_pb in their columns, which the
  /// basis change treats like master couplings. Faces with only boundary
  /// nodes are given to the multipliers of the nearest interior nodes
  /// (MortarStatistics::rim_faces). For interfaces whose slave boundary
  /// meets a Dirichlet boundary or another interface.
  remove,
};

struct MortarOptions {
  MultiplierBasis basis = MultiplierBasis::dual;
  SurfaceBoundary boundary = SurfaceBoundary::keep;
  /// How far along the slave normals the contact search looks (absolute,
  /// a length): a slave face's box is that of the prism it sweeps to ± this
  /// distance along its normal field (contact_search.hh). ≤ 0: the largest
  /// slave face diameter. Master faces outside are never coupled, so it
  /// must exceed the largest initial gap at which contact is to be detected.
  /// It also bounds the gap of a multiplier: a slave node whose normalised
  /// weighted gap g̃_p / D_pp exceeds it carries none (see has_multiplier()).
  double search_distance = 0.0;
  /// Gauss rule on the integration triangles (total degree; 2D: on the
  /// intervals). D and M of affine faces need 2; warped quads / curved
  /// surfaces profit from more.
  int quadrature_order = 4;
  /// Couple a pair only if the master face's normal opposes the slave's
  /// (n_m·n_s < 0 at the face centres): avoids the back side of a body.
  bool require_opposing_normals = true;
  /// Integration triangles (intervals) smaller than this fraction of the
  /// slave face are dropped; faces covered by less are left out.
  double min_relative_area = 1e-12;
  /// Keep the integration points (about 100 bytes each) for
  /// MortarCoupling::weighted_gap_derivatives().
  bool keep_integration_points = false;
};

/// One integration point as the coupling assembled it (kept with
/// keep_integration_points): the slave face and ξ on it, the master face
/// and η, the weight (with the slave area element), and the multipliers
/// that are nonzero there (φ_r(ξ) of slave node row[r]).
struct GapPoint {
  int slave_face = -1;
  int master_face = -1;
  std::array<double, 2> xi{};
  std::array<double, 2> eta{};
  double w = 0.0;
  int n_rows = 0;
  std::array<int, 4> row{};
  std::array<double, 4> phi{};
};

/// The gradient and Hessian of Φ = Σ_p λ_p g̃_p with respect to the node
/// coordinates, slave node i at the dofs d·i + c, master node k at
/// d·(n_slave + k) + c (see detail/gap_derivatives.hh for what is held
/// fixed: exact on a closed flat contact; on curved ones the master's
/// curvature at its edges is missing).
struct WeightedGapDerivatives {
  std::vector<double> gradient;
  Matrix hessian;  ///< symmetric, full d×d blocks
};

struct MortarStatistics {
  long candidate_pairs = 0;      ///< from the box search
  long overlapping_pairs = 0;    ///< pairs with a segment of positive area
  long segments = 0;             ///< integration triangles (2D: intervals)
  long projection_failures = 0;  ///< pairs skipped: a master vertex did not project
  long lost_points = 0;          ///< quadrature points whose projection failed (left out)
  long sliver_faces = 0;         ///< dual: ω too thin for biorthogonality, lumped φ = N used
  long rim_faces = 0;            ///< remove: covered faces with only rim nodes, given to neighbours
  long dropped_faces = 0;        ///< remove: covered rim-only faces left out (no multiplier node
                                 ///< anywhere on their connected part of the surface)
  long distant_nodes = 0;        ///< covered slave nodes without a multiplier: gap beyond the search distance
  double search_seconds = 0;
  double integration_seconds = 0;  ///< segments, bases, assembly
};

class MortarCoupling {
 public:
  /// Takes the surfaces by value (they are small); throws std::invalid_argument
  /// for inconsistent surfaces (validate_surface), different dimensions or
  /// face types of different dimension, or a quadrature order out of range.
  MortarCoupling(Surface slave, Surface master, const MortarOptions& options = {});

  /// Convenience: surfaces from boundary names (make_surface). The two meshes
  /// may be the same object (two bodies in one mesh).
  MortarCoupling(const grid::Mesh& slave_mesh, const std::vector<std::string>& slave_boundaries,
                 const grid::Mesh& master_mesh, const std::vector<std::string>& master_boundaries,
                 const MortarOptions& options = {});

  const Surface& slave() const { return slave_; }
  const Surface& master() const { return master_; }
  const MortarOptions& options() const { return options_; }
  int n_slave_nodes() const { return slave_.n_nodes(); }
  int n_master_nodes() const { return master_.n_nodes(); }

  /// n_slave × n_slave. Dual basis: diagonal, except (boundary = remove) for
  /// the columns of surface boundary nodes.
  const Matrix& D() const { return D_; }
  /// n_slave × n_master.
  const Matrix& M() const { return M_; }
  /// D_pp per slave node (0 where uncovered).
  const std::vector<double>& d_diagonal() const { return d_diag_; }
  /// g̃_p per slave node (see top; positive when the surfaces are apart).
  const std::vector<double>& weighted_gap() const { return gap_; }
  /// The vector ∫φ_p (Φ(x) − x) dΓ (g̃_p is its n_p component).
  const std::vector<grid::Point>& weighted_gap_vector() const { return gap_vector_; }
  /// c_p = ∫φ_p (n_p·n) m/(n·m) dΓ per slave node (n the projection
  /// direction, m the master face's unit normal at the projected point):
  /// the first-order change of g̃_p with the surfaces' motion, δg̃_p ≈
  /// c_p·(Σ_k M_pk δ_k − Σ_q D_pq δ_q)/D_pp where they touch (Popp et al.,
  /// IJNME 83, 2010, the projection's derivative; with D, M and n frozen
  /// the direction would be D_pp n_p, which misses how a slave point slides
  /// along a master face inclined to n). Equal to D_pp n_p on matching
  /// normals; n where |n·m| < 0.2 (a grazing projection).
  const std::vector<grid::Point>& constraint_directions() const { return constraint_direction_; }
  /// Φ = Σ_p λ_p g̃_p's derivatives (λ per slave node, λ_p φ_p = 0 skips
  /// p's support). Throws std::logic_error unless the coupling was built
  /// with keep_integration_points.
  WeightedGapDerivatives weighted_gap_derivatives(const std::vector<double>& lambda) const;
  /// Averaged unit outer normals n_p of the slave surface (the normal field).
  const std::vector<grid::Point>& normals() const { return normals_; }
  /// ∫N_p dΓ over the whole slave surface.
  const std::vector<double>& slave_area() const { return area_; }
  /// ∫_covered N_p dΓ / ∫N_p dΓ: 1 on fully covered nodes (all faces
  /// around p covered; exactly 1 on flat faces), 0 on uncovered ones.
  const std::vector<double>& coverage() const { return coverage_; }
  /// 1 for slave nodes on the boundary of the slave surface.
  const std::vector<char>& on_surface_boundary() const { return on_boundary_; }
  /// 1 for slave nodes that carry a multiplier (covered, D_pp > 0, not
  /// removed at the surface boundary, g̃_p / D_pp ≤ the search distance):
  /// the rows of the constraints. The gap bound matters where the search
  /// distance cuts the master surface short of a slave face (a slave facing
  /// a steep or curved master): such faces are covered only in part, and a
  /// node covered by a sliver gets a tiny D_pp and, through the biorthogonal
  /// basis on that sliver, M_pk / D_pp of order 1–10 with alternating signs
  /// (measured: Σ_k |M_pk| / D_pp = 17 at a node with 1e-4 coverage). Such
  /// a row makes the basis change T = I + E ill-conditioned and the smoother
  /// in the transformed variables slow, although the node, farther away than
  /// the search distance, can never touch.
  const std::vector<char>& has_multiplier() const { return has_multiplier_; }
  /// The search distance used (options().search_distance, or the default).
  double search_distance() const { return search_distance_; }
  /// Σ over slave faces of the covered measure |ω| (= Σ_pq D_pq): the part
  /// of the slave surface that projects onto the master surface.
  double overlap_area() const { return overlap_area_; }
  const MortarStatistics& statistics() const { return stats_; }
  /// One paragraph: surfaces, options, sizes, statistics, timings.
  std::string summary() const;

 private:
  void build();

  Surface slave_, master_;
  MortarOptions options_;
  Matrix D_, M_;
  std::vector<double> d_diag_, gap_, area_, coverage_;
  std::vector<grid::Point> gap_vector_, normals_, constraint_direction_;
  std::vector<char> on_boundary_, has_multiplier_;
  std::vector<GapPoint> points_;  // with keep_integration_points
  double overlap_area_ = 0.0;
  double search_distance_ = 0.0;
  MortarStatistics stats_;
};

}  // namespace cmg::transfer
