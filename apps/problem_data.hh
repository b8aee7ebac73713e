// The mesh-independent data of a `contactmg run` — materials and boundary
// data of the parameter file — resolved against a mesh's physical names into
// the structs of contact/ (assembly.hh, boundary_conditions.hh).
#pragma once

#include <map>
#include <string>
#include <vector>

#include "apps/run_config.hh"
#include "contact/boundary_conditions.hh"
#include "contact/expression.hh"
#include "contact/material.hh"
#include "grid/mesh.hh"

namespace cmg::apps {

struct ProblemData {
  int block_size = 1;
  bool elastic = true;  ///< elasticity / signorini (else laplace / obstacle)
  std::map<int, contact::LinearElasticMaterial> elastic_materials;
  /// The same cells with their material models (large deformation: some
  /// model is not linear).
  std::map<int, contact::HyperelasticMaterial> hyperelastic_materials;
  bool large_deformation = false;
  std::map<int, double> conductivity;
  std::vector<contact::BoundaryCondition> conditions;
  contact::VectorExpression body_force;
  contact::Expression source{0.0};
};

/// forced: material id -> [materials.NAME] given by a [[body]]'s material key
/// (takes precedence over the volume names). Throws InputError naming the
/// key for names the mesh lacks, missing materials and bad expressions.
ProblemData resolve_problem(const RunConfig& c, const grid::Mesh& mesh, const std::map<int, std::string>& forced);

}  // namespace cmg::apps
