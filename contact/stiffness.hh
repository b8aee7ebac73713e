// Stiffness matrices of the Laplace operator and of linear elasticity on
// P1 (tri3, tet4) and Q1 (quad4, hex8) elements, summed straight into the
// value array of a fixed CSR pattern (sparsity.hh).
//
// Why this shape: the pattern is built once per mesh, and everything later
// (Dirichlet elimination, reassembly in a nonlinear loop, Galerkin coarse
// operators) reuses it. Per cell the kernel computes the element matrix in
// registers (compile-time sizes per cell type) and finds each node pair's
// block by one binary search in a sorted row. On affine simplices the
// gradients are constant, so the "quadrature" is a single point weighted by
// the volume; Q1 uses the 2^d Gauss rule (exact on parallelograms).
//
// Cells are looked up by material id; an id without a material throws
// std::runtime_error naming the id (and its physical name, if the mesh has one).
#pragma once

#include <map>
#include <string>

#include "contact/material.hh"
#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::contact {

/// A += ∫ k ∇u·∇v. A must have (at least) the pattern stiffness_pattern(mesh, 1).
void add_laplace_stiffness(const grid::Mesh& mesh, const std::map<int, double>& conductivity, solver::Matrix& A);

/// A += ∫ σ(u):ε(v), block size mesh.dim (plane strain in 2D). A must have the
/// pattern stiffness_pattern(mesh, mesh.dim): all rows of a node share their columns.
void add_elasticity_stiffness(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& materials,
                              solver::Matrix& A);

/// Human-readable name of a material id for messages: `"steel" (id 3)` or `id 3`.
std::string material_label(const grid::Mesh& mesh, int id);
/// The physical name of a material id, or `id 3` if the mesh has none.
std::string material_name(const grid::Mesh& mesh, int id);

}  // namespace cmg::contact
