// Discretisation errors against a known exact solution, for convergence
// tests and for the verification runs of apps/.
//
// The discrete field is the P1/Q1 interpolant of the nodal vector u_h
// (node-major, block size 1..3); integrals use a quadrature of high degree
// (default 6) so that the error of the quadrature stays far below the
// discretisation error for smooth exact solutions.
#pragma once

#include <array>
#include <functional>
#include <map>

#include "contact/material.hh"
#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::contact {

/// Exact values (components beyond the block size are ignored).
using ExactValue = std::function<std::array<double, 3>(const grid::Point&)>;
/// Exact gradient, ∂u_i/∂x_j at index 3i + j (scalar: row 0).
using ExactGradient = std::function<std::array<double, 9>(const grid::Point&)>;

/// ‖u − u_h‖_L2.
double l2_error(const grid::Mesh& mesh, const solver::Vector& u_h, int block_size, const ExactValue& exact,
                int order = 6);

/// |u − u_h|_H1 = ‖∇(u − u_h)‖_L2 (the energy norm of the Laplacian with k = 1).
double h1_seminorm_error(const grid::Mesh& mesh, const solver::Vector& u_h, int block_size,
                         const ExactGradient& exact_gradient, int order = 6);

/// Energy norm of linear elasticity (∫ σ(e):ε(e))^½, e = u − u_h, block size mesh.dim.
double energy_error(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                    const solver::Vector& u_h, const ExactGradient& exact_gradient, int order = 6);

/// The nodal error of a patch test over the nodes and the first
/// `components` components: max |u_h(x_p) − u(x_p)| and max |u(x_p)|.
struct NodalError {
  double max_error = 0.0, max_exact = 0.0;
  double relative() const { return max_exact > 0 ? max_error / max_exact : max_error; }
};
NodalError nodal_error(const grid::Mesh& mesh, const solver::Vector& u_h, int block_size, const ExactValue& exact,
                       int components);
/// max |σ_c − σ_0| over the cells c and the stress components, relative to
/// max |σ_0| (absolute if σ_0 = 0): 0 for a constant stress state, the other
/// half of a patch test.
double relative_stress_spread(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                              const solver::Vector& u_h);

}  // namespace cmg::contact
