// Hertz's solution of frictionless contact between two elastic bodies whose
// surfaces near the first point of contact are parabolic (H. Hertz, "Über die
// Berührung fester elastischer Körper", J. reine angew. Math. 92, 1882;
// K. L. Johnson, "Contact Mechanics", Cambridge University Press 1985,
// ch. 4), as the reference a computed contact is checked against:
//
//   3D (solids of revolution):       a = (3FR/(4E*))^(1/3),  p₀ = 3F/(2πa²);
//   2D (parallel cylinders, plane    a = sqrt(4FR/(πE*)),    p₀ = 2F/(πa),
//       strain, F per unit length):
//
// with the effective radius 1/R = 1/R₁ + 1/R₂ and the effective modulus
// 1/E* = (1−ν₁²)/E₁ + (1−ν₂²)/E₂ (a rigid body: E = ∞). a is the contact
// radius (3D) or half-width (2D), p₀ the peak pressure.
//
// Limitation: Hertz assumes half-spaces and small a/R; at a/R ≈ 0.12 the
// discrete problem of a finite body converges to a p_max about 0.5 % above p₀
// (tests/test_contact_hertz.cc), which bounds how close a comparison can get.
#pragma once

#include <limits>
#include <vector>

#include "contact/signorini.hh"
#include "grid/mesh.hh"

namespace cmg::contact {

/// Hertz's contact radius (2D: half-width) and peak pressure.
struct HertzSolution {
  double a = 0.0;
  double p0 = 0.0;
};

/// E* from the two bodies' E and ν; the defaults make the second body rigid.
/// Throws std::invalid_argument for E ≤ 0 or |ν| outside (−1, 0.5).
double effective_modulus(double young1, double poisson1, double young2 = std::numeric_limits<double>::infinity(),
                         double poisson2 = 0.0);

/// R from the two radii of curvature; the default makes the second body flat.
/// Throws std::invalid_argument for a radius ≤ 0.
double effective_radius(double radius1, double radius2 = std::numeric_limits<double>::infinity());

/// Hertz's a and p₀ for the normal force F ≥ 0 (2D: per unit length), the
/// effective radius R and modulus E*. Throws std::invalid_argument for
/// dim ∉ {2, 3}, F < 0 or R, E* ≤ 0 (the message names the value).
HertzSolution hertz_solution(int dim, double force, double radius, double e_star);

/// A computed contact next to Hertz's prediction for its own contact force.
struct HertzComparison {
  int dim = 3;
  double force = 0.0;           ///< F: the normal component of the total contact force
  double radius = 0.0;          ///< R (effective)
  double e_star = 0.0;          ///< E* (effective)
  HertzSolution hertz;          ///< a, p₀ for F
  double max_pressure = 0.0;    ///< measured p_max (nodal)
  double contact_radius = 0.0;  ///< measured radius of the active set (ContactSummary::contact_radius)
  /// Largest edge of the boundary facets touching an active node: the active
  /// set is resolved to this, so |contact_radius − a| below it is agreement.
  double mesh_size = 0.0;

  double pressure_ratio() const { return hertz.p0 > 0 ? max_pressure / hertz.p0 : 0.0; }
  double radius_ratio() const { return hertz.a > 0 ? contact_radius / hertz.a : 0.0; }
};

/// Compares the contact `summary` of a solution on `mesh` with Hertz.
/// `contact_nodes[i]` is the mesh node of summary entry i. F is the total
/// force's component along the active nodes' mean constraint normal (the
/// pressure's resultant; tangential parts only come from non-parallel
/// normals). Throws std::invalid_argument if the sizes do not match.
HertzComparison compare_with_hertz(const ContactSummary& summary, const grid::Mesh& mesh,
                                   const std::vector<int>& contact_nodes, double radius, double e_star);

}  // namespace cmg::contact
