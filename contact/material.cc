#include "contact/material.hh"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace cmg::contact {

void LinearElasticMaterial::validate(const std::string& name) const {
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

}  // namespace cmg::contact
