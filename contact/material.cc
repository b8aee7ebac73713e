#include "contact/material.hh"

#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace cmg::contact {

void IsotropicConstants::validate(const std::string& name) const {
  auto fail = [&](const std::string& what, double value, const std::string& rule) {
    std::ostringstream s;
    s.precision(12);  // enough to recognise the input, without binary noise (0.7, not 0.69999999999999996)
    s << "material \"" << name << "\": " << what << " = " << value << " " << rule;
    throw std::runtime_error(s.str());
  };
  if (!(young > 0.0) || !std::isfinite(young)) fail("Young's modulus", young, "must be positive and finite");
  if (!(poisson < 0.5))
    fail("Poisson ratio", poisson,
         "must be below 0.5 (0.5 is incompressible, which this displacement formulation "
         "cannot represent)");
  if (!(poisson > -1.0)) fail("Poisson ratio", poisson, "must be above -1");
}

double LinearElasticMaterial::energy_density(const Tensor& H) const {
  const Tensor eps = 0.5 * (H + H.transpose());
  const double tr = eps.trace();
  return mu() * eps.squaredNorm() + 0.5 * lambda() * tr * tr;
}

Tensor LinearElasticMaterial::first_derivative(const Tensor& H) const {
  const Tensor eps = 0.5 * (H + H.transpose());
  return 2.0 * mu() * eps + lambda() * eps.trace() * Tensor::Identity();
}

Tangent LinearElasticMaterial::second_derivative(const Tensor&) const {
  const double l = lambda(), m = mu();
  Tangent C = Tangent::Zero();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int q = 0; q < 3; ++q)
          C(3 * i + j, 3 * k + q) = l * (i == j) * (k == q) + m * ((i == k) * (j == q) + (i == q) * (j == k));
  return C;
}

namespace {

Tensor deformation_gradient(const Tensor& H) { return Tensor::Identity() + H; }

}  // namespace

double StVenantKirchhoffMaterial::energy_density(const Tensor& H) const {
  const Tensor F = deformation_gradient(H);
  const Tensor E = 0.5 * (F.transpose() * F - Tensor::Identity());
  const double tr = E.trace();
  return mu() * E.squaredNorm() + 0.5 * lambda() * tr * tr;
}

Tensor StVenantKirchhoffMaterial::first_derivative(const Tensor& H) const {
  const Tensor F = deformation_gradient(H);
  const Tensor E = 0.5 * (F.transpose() * F - Tensor::Identity());
  const Tensor S = lambda() * E.trace() * Tensor::Identity() + 2.0 * mu() * E;
  return F * S;
}

Tangent StVenantKirchhoffMaterial::second_derivative(const Tensor& H) const {
  const double l = lambda(), m = mu();
  const Tensor F = deformation_gradient(H);
  const Tensor E = 0.5 * (F.transpose() * F - Tensor::Identity());
  const Tensor S = l * E.trace() * Tensor::Identity() + 2.0 * m * E;
  const Tensor B = F * F.transpose();
  Tangent C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int q = 0; q < 3; ++q)
          C(3 * i + j, 3 * k + q) =
              (i == k) * S(q, j) + l * F(i, j) * F(k, q) + m * F(i, q) * F(k, j) + m * B(i, k) * (j == q);
  return C;
}

void NeoHookeMaterial::validate(const std::string& name) const {
  IsotropicConstants::validate(name);
  if (!(poisson >= 0.0)) {
    std::ostringstream s;
    s.precision(12);
    s << "material \"" << name << "\": Poisson ratio = " << poisson
      << " must be >= 0 for neo-Hooke (lambda = " << lambda() << " < 0 makes its energy unbounded below as det F -> 0)";
    throw std::runtime_error(s.str());
  }
}

double NeoHookeMaterial::energy_density(const Tensor& H) const {
  const Tensor F = deformation_gradient(H);
  const double J = F.determinant();
  if (!(J > 0.0)) return std::numeric_limits<double>::infinity();
  const double lnJ = std::log(J), m = mu();
  return 0.5 * m * (F.squaredNorm() - 3.0) - m * lnJ + 0.5 * lambda() * lnJ * lnJ;
}

Tensor NeoHookeMaterial::first_derivative(const Tensor& H) const {
  const Tensor F = deformation_gradient(H);
  const double J = F.determinant();
  if (!(J > 0.0)) return Tensor::Constant(std::numeric_limits<double>::quiet_NaN());
  const Tensor Finv_T = F.inverse().transpose();
  return mu() * (F - Finv_T) + lambda() * std::log(J) * Finv_T;
}

Tangent NeoHookeMaterial::second_derivative(const Tensor& H) const {
  const Tensor F = deformation_gradient(H);
  const double J = F.determinant();
  if (!(J > 0.0)) return Tangent::Constant(std::numeric_limits<double>::quiet_NaN());
  const Tensor Fi = F.inverse();
  const double l = lambda(), m = mu(), c = m - l * std::log(J);
  Tangent C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        for (int q = 0; q < 3; ++q)
          C(3 * i + j, 3 * k + q) = m * (i == k) * (j == q) + c * Fi(j, k) * Fi(q, i) + l * Fi(j, i) * Fi(q, k);
  return C;
}

HyperelasticMaterial make_material(const std::string& model, double young, double poisson) {
  if (model == "linear") return LinearElasticMaterial{young, poisson};
  if (model == "svk") return StVenantKirchhoffMaterial{young, poisson};
  if (model == "neo-hooke") return NeoHookeMaterial{young, poisson};
  throw std::invalid_argument("material model \"" + model + "\" is not one of: linear, svk, neo-hooke");
}

std::string model_name(const HyperelasticMaterial& m) {
  return std::visit(
      [](const auto& x) -> std::string {
        using T = std::decay_t<decltype(x)>;
        if constexpr (std::is_same_v<T, LinearElasticMaterial>)
          return "linear";
        else if constexpr (std::is_same_v<T, StVenantKirchhoffMaterial>)
          return "svk";
        else
          return "neo-hooke";
      },
      m);
}

}  // namespace cmg::contact
