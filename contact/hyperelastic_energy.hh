// The stored energy of hyperelastic bodies at a state u, with its gradient
// and Hessian: what the outer trust-region loop of large-deformation contact
// (Youett, Sander & Kornhuber, SIAM J. Sci. Comput. 41 (2019) B114) asks
// for at every step.
//
//   J(u)   = Σ_cells ∫ W(∇u) dx,
//   ∇J(u)  : (∇J)_(a,i)       = ∫ P_ij(∇u) ∂_j N_a,
//   ∇²J(u) : (∇²J)_(a,i),(b,k) = ∫ C_ijkl(∇u) ∂_j N_a ∂_l N_b,
//
// with W, P = ∂W/∂H, C = ∂²W/∂H∂H of the cell's material (material.hh), on
// P1 and Q1 cells (one point on simplices, the 2^d Gauss rule on Q1, as the
// linear stiffness). The Hessian is summed into the same block pattern as
// the linear stiffness (stiffness_pattern(mesh, mesh.dim)), so a nonlinear
// loop assembles into one matrix and one pattern at every step, and the
// Galerkin hierarchy built on it is reused. Loads are linear and stay with
// the caller (−fᵀu). For the linear material the Hessian is the stiffness
// matrix and J(u) = ½uᵀKu.
//
// A cell where det(I + ∇u) ≤ 0 at a quadrature point makes a neo-Hooke
// energy +∞: HyperelasticEvaluation::inverted_cell names the first such
// cell (for every material, so a caller can refuse inverted states of an
// SVK body too), and the gradient and Hessian of an inverted state are not
// defined (std::domain_error).
#pragma once

#include <map>

#include "contact/material.hh"
#include "contact/postprocess.hh"
#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::contact {

struct HyperelasticEvaluation {
  double energy = 0.0;     ///< J(u); +∞ if a neo-Hooke cell is inverted
  int inverted_cell = -1;  ///< first cell with det F ≤ 0 at a quadrature point, -1 if none
  double min_det = 0.0;    ///< smallest det F over all quadrature points
};

/// J(u) (u node-major, block size mesh.dim). Throws std::runtime_error for a
/// material id without a material, an invalid material, a degenerate cell.
HyperelasticEvaluation hyperelastic_energy(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                                           const solver::Vector& u);

/// gradient += ∇J(u) (resized and zeroed if its size is wrong). Throws
/// std::domain_error at an inverted state (the cell named).
void add_hyperelastic_gradient(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                               const solver::Vector& u, solver::Vector& gradient);

/// H += ∇²J(u); H must have the pattern stiffness_pattern(mesh, mesh.dim).
/// Not definite in general (SVK in compression, neo-Hooke far from the
/// reference state). Throws std::domain_error at an inverted state.
void add_hyperelastic_hessian(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                              const solver::Vector& u, solver::Matrix& H);
/// Both in one pass over the cells (the element state and the material's
/// derivatives computed once): what a Newton or SQP step needs.
void add_hyperelastic_gradient_and_hessian(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                                           const solver::Vector& u, solver::Vector& gradient, solver::Matrix& H);

/// The Cauchy (true) stress σ = J⁻¹ P Fᵀ of each cell at the state u, the
/// weighted mean over its quadrature points, in the Voigt order of
/// postprocess.hh (2D plane strain: σ_zz from P_zz). For the linear
/// material it is the small-strain stress only to first order in ∇u.
/// Throws std::domain_error at an inverted cell.
std::vector<Stress> cauchy_stress(const grid::Mesh& mesh, const std::map<int, HyperelasticMaterial>& materials,
                                  const solver::Vector& u);

}  // namespace cmg::contact
