// Materials of elastic bodies, as stored energy densities.
//
// A material gives, at a state (the displacement gradient H = ∇u at a point),
// the energy density W(H), its first derivative P = ∂W/∂H and its second
// derivative C = ∂²W/∂H∂H. The assembler turns these into J(u), ∇J(u) and
// ∇²J(u); that is all the large-deformation loop (DESIGN.md) needs from a
// material. Small-strain linear elasticity is the special case whose W is
// quadratic, so C does not depend on H and the Hessian is the stiffness
// matrix; its assembly uses lambda() and mu() directly for speed.
//
// Tensors are 3×3 also in 2D: a 2D state has zero third row and column,
// which is plane strain (ε_zz = 0, σ_zz = λ tr ε).
//
// The hyperelastic materials of large deformations (St. Venant–Kirchhoff,
// compressible neo-Hooke; Youett, Sander & Kornhuber, SIAM J. Sci. Comput.
// 41 (2019), Sec. 5) satisfy the same concept, with F = I + H; the variant
// HyperelasticMaterial holds any of the three, chosen by model name.
#pragma once

#include <Eigen/Core>
#include <concepts>
#include <string>
#include <variant>

namespace cmg::contact {

/// Displacement gradient H_ij = ∂u_i/∂x_j, or a stress/first derivative.
using Tensor = Eigen::Matrix3d;
/// Second derivative ∂²W/∂H_ij∂H_kl at row 3i+j, column 3k+l.
using Tangent = Eigen::Matrix<double, 9, 9>;

/// What the assembler of an energy requires of a material.
template <class M>
concept EnergyDensity = requires(const M& m, const Tensor& H) {
  { m.energy_density(H) } -> std::convertible_to<double>;
  { m.first_derivative(H) } -> std::convertible_to<Tensor>;
  { m.second_derivative(H) } -> std::convertible_to<Tangent>;
};

/// The isotropic constants every material here is given by: E and ν, and
/// the Lamé constants λ, μ they define.
struct IsotropicConstants {
  double young = 0.0;    ///< Young's modulus E > 0
  double poisson = 0.0;  ///< Poisson ratio, -1 < ν < 0.5

  double lambda() const { return young * poisson / ((1.0 + poisson) * (1.0 - 2.0 * poisson)); }
  double mu() const { return young / (2.0 * (1.0 + poisson)); }

  /// Throws std::runtime_error naming the material and the offending value
  /// if E ≤ 0, ν ≥ 0.5 (incompressible: P1 locks and λ is infinite) or ν ≤ -1.
  void validate(const std::string& name) const;
};

/// Isotropic linear elasticity, W = μ ε:ε + ½λ (tr ε)² with ε = ½(H + Hᵀ).
/// Plane strain in 2D. Plain value type; validate() before use.
struct LinearElasticMaterial : IsotropicConstants {
  double energy_density(const Tensor& H) const;
  /// σ = 2μ ε + λ tr(ε) I (symmetric, so it is ∂W/∂H for the nonsymmetric H too).
  Tensor first_derivative(const Tensor& H) const;
  /// C_ijkl = λ δ_ij δ_kl + μ (δ_ik δ_jl + δ_il δ_jk); independent of H.
  Tangent second_derivative(const Tensor& H) const;
};

static_assert(EnergyDensity<LinearElasticMaterial>);

/// St. Venant–Kirchhoff: W = μ tr E² + ½λ (tr E)², E = ½(FᵀF − I), the
/// linear material's law applied to the Green–Lagrange strain. Objective, but not polyconvex: under
/// strong compression W has a maximum and its Hessian is indefinite (the
/// outer trust-region loop must cope); W is finite even for det F ≤ 0.
struct StVenantKirchhoffMaterial : IsotropicConstants {
  double energy_density(const Tensor& H) const;
  /// P = F S, S = λ tr E I + 2μ E.
  Tensor first_derivative(const Tensor& H) const;
  /// ∂P_ij/∂F_kl = δ_ik S_lj + λ F_ij F_kl + μ F_il F_kj + μ (FFᵀ)_ik δ_jl.
  Tangent second_derivative(const Tensor& H) const;
};

/// Compressible neo-Hooke: W = ½μ (tr C − 3) − μ ln J + ½λ (ln J)², C = FᵀF,
/// J = det F; W = +∞ for J ≤ 0 (an inverted element has infinite energy, so
/// a step that inverts one is rejected by any descent test). λ, μ are the
/// Lamé constants of the small-strain limit, where W agrees with the linear
/// material to second order.
struct NeoHookeMaterial : IsotropicConstants {
  /// As the constants' check, and ν ≥ 0: with λ < 0 the term ½λ (ln J)²
  /// outgrows −μ ln J as J → 0, so W is unbounded below.
  void validate(const std::string& name) const;
  /// +∞ for det F ≤ 0.
  double energy_density(const Tensor& H) const;
  /// P = μ (F − F⁻ᵀ) + λ ln J F⁻ᵀ (NaN for det F ≤ 0: check the energy first).
  Tensor first_derivative(const Tensor& H) const;
  /// ∂P_ij/∂F_kl = μ δ_ik δ_jl + (μ − λ ln J) F⁻¹_jk F⁻¹_li + λ F⁻¹_ji F⁻¹_lk.
  Tangent second_derivative(const Tensor& H) const;
};

static_assert(EnergyDensity<StVenantKirchhoffMaterial>);
static_assert(EnergyDensity<NeoHookeMaterial>);

/// One of the materials, as chosen by `[materials.X] model`.
using HyperelasticMaterial = std::variant<LinearElasticMaterial, StVenantKirchhoffMaterial, NeoHookeMaterial>;

/// "linear", "svk", "neo-hooke" with the given E and ν; throws
/// std::invalid_argument for another name (listing the known ones).
HyperelasticMaterial make_material(const std::string& model, double young, double poisson);
/// The model name of a material ("linear", "svk", "neo-hooke").
std::string model_name(const HyperelasticMaterial& m);

}  // namespace cmg::contact
