// Quantities derived from a displacement: cell stresses, von Mises stress,
// strain energy and the potential energy of the discrete problem.
//
// Stresses go through the material's energy interface (first_derivative at
// the cell centroid), so a later hyperelastic material gets them for free
// (then as first Piola–Kirchhoff stress).
#pragma once

#include <array>
#include <map>
#include <string>
#include <vector>

#include "contact/assembly.hh"
#include "contact/material.hh"
#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::contact {

/// A symmetric stress in Voigt order xx, yy, zz, yz, xz, xy — in 2D too
/// (plane strain: yz = xz = 0, zz = λ(ε_xx + ε_yy)), so that writers and
/// reports need no case distinction.
using Stress = std::array<double, 6>;

/// Names of the Stress components, in order.
const std::array<const char*, 6>& stress_component_names();

/// Stress at each cell's centroid. u: node-major displacement, block size mesh.dim.
/// Throws std::runtime_error for a material id without material.
std::vector<Stress> cell_stress(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                                const solver::Vector& u);

/// von Mises stress sqrt(½[(σxx−σyy)² + (σyy−σzz)² + (σzz−σxx)²] + 3(σyz² + σxz² + σxy²)).
double von_mises(const Stress& s);

/// Strain energy ∫ W(∇u) (= ½∫σ:ε for linear elasticity).
double strain_energy(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                     const solver::Vector& u);

/// Physical potential energy ½uᵀKu − fᵀu of the assembled problem at x:
/// ½xᵀAx − bᵀx + energy_offset (exact when x_fixed = g).
double potential_energy(const LinearSystem& system, const solver::Vector& x);

}  // namespace cmg::contact
