// Assembly of the linear problems of the first issue — the Laplace equation
// and small-strain linear elasticity — into the form every solver of
// solver/ takes: minimise ½xᵀAx − bᵀx with A symmetric positive definite,
// node-major blocks, Dirichlet dofs marked fixed.
//
// Steps (each also public, for reassembly and timing): pattern from the node
// graph (sparsity.hh), element matrices into the pattern (stiffness.hh),
// volume and Neumann loads and Dirichlet data (boundary_conditions.hh), then
// the symmetric elimination of the Dirichlet dofs.
//
// Whether the Dirichlet data fix the rigid-body motions is not checked here
// (contact can still be added on top); call check_rigid_modes_fixed
// (rigid_modes.hh) before handing a pure Dirichlet/Neumann problem to a solver.
#pragma once

#include <map>
#include <utility>
#include <vector>

#include "contact/boundary_conditions.hh"
#include "contact/expression.hh"
#include "contact/material.hh"
#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::contact {

struct LinearSystem {
  solver::Matrix A;                 ///< SPD; identity rows/columns at fixed dofs
  solver::Vector b;                 ///< b_fixed = g
  solver::DofMask fixed;            ///< Dirichlet dofs (and dofs of nodes in no cell)
  solver::Vector dirichlet_values;  ///< g at fixed dofs, 0 elsewhere
  int block_size = 1;
  /// Physical energy ½uᵀKu − fᵀu = ½xᵀAx − bᵀx + energy_offset at x = u.
  double energy_offset = 0.0;

  LinearSystem() = default;
  LinearSystem(const LinearSystem&) = default;
  LinearSystem& operator=(const LinearSystem&) = default;
  // Eigen 3.4's SparseMatrix has no move operations: a "move" would copy
  // (over 1 s at 1e6 dofs). These swap instead.
  LinearSystem(LinearSystem&& other) noexcept { swap(other); }
  LinearSystem& operator=(LinearSystem&& other) noexcept {
    swap(other);
    return *this;
  }
  void swap(LinearSystem& other) noexcept {
    A.swap(other.A);
    b.swap(other.b);
    fixed.swap(other.fixed);
    dirichlet_values.swap(other.dirichlet_values);
    std::swap(block_size, other.block_size);
    std::swap(energy_offset, other.energy_offset);
  }
};

/// −div(k ∇u) = source, k per material id. Neumann values are fluxes k ∂u/∂n.
/// Throws std::runtime_error for an unknown boundary name, a material id
/// without conductivity, k ≤ 0, or an expression that fails to evaluate.
struct AssemblyTiming;

///
/// energy_offset_rows ≥ 0 (both assemblies): energy_offset counts the
/// Dirichlet terms of the first energy_offset_rows dofs only — a parallel
/// run's rank, whose owned dofs come first in its local mesh, gets its share
/// of the global offset (see apply_dirichlet); −1: all.
LinearSystem assemble_laplace(const grid::Mesh& mesh, const std::map<int, double>& conductivity_per_material,
                              const Expression& source, const std::vector<BoundaryCondition>& bcs,
                              AssemblyTiming* timing = nullptr, long energy_offset_rows = -1);

/// −div σ(u) = body_force with σ = 2μ ε + λ tr ε I (plane strain in 2D),
/// block size mesh.dim. Neumann values are tractions σn. Throws
/// std::runtime_error for an unknown boundary name, a material id without
/// material, or an invalid material (LinearElasticMaterial::validate).
LinearSystem assemble_elasticity(const grid::Mesh& mesh, const std::map<int, LinearElasticMaterial>& per_material_id,
                                 const VectorExpression& body_force, const std::vector<BoundaryCondition>& bcs,
                                 AssemblyTiming* timing = nullptr, long energy_offset_rows = -1);

/// Wall-clock seconds of the steps of an assembly (filled when a pointer is
/// passed to assemble_laplace / assemble_elasticity).
/// time_elasticity_assembly adds matrix-vector products with its matrix,
/// measured in the same run — the figure of merit is
/// total / matvec (DESIGN: assembly should cost at most ~50 matvecs).
struct AssemblyTiming {
  long n_dofs = 0, nnz = 0;
  double pattern = 0, stiffness = 0, loads = 0, dirichlet = 0, total = 0;
  double matvec = 0;  ///< mean of n_matvecs products y = A x
  int n_matvecs = 0;
};
AssemblyTiming time_elasticity_assembly(const grid::Mesh& mesh,
                                        const std::map<int, LinearElasticMaterial>& per_material_id,
                                        const VectorExpression& body_force, const std::vector<BoundaryCondition>& bcs,
                                        int n_matvecs = 20);

}  // namespace cmg::contact
