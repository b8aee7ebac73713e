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

}  // namespace cmg::contact
