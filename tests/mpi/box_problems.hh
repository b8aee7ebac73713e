// The box-constrained problems of the MPI tests of TNNMG and its competitors:
// a membrane pushed onto a bowl (scalar, tri3/quad4) and a 3D elastic body
// pressed onto a curved rigid foundation (a box on u_z at the bottom face,
// tet4/hex8), assembled on any mesh (serial or a rank's local one).
#pragma once

#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "contact/assembly.hh"
#include "grid/mesh.hh"

namespace cmg::parallel::test {

inline constexpr double inf = std::numeric_limits<double>::infinity();

struct Problem {
  std::string name;
  grid::CellType type;
  int n, refinements;
  bool elasticity;
};

inline contact::LinearSystem assemble(const Problem& p, const grid::Mesh& mesh) {
  std::vector<contact::BoundaryCondition> bcs;
  if (p.elasticity) {  // pressed down from the top (z = 1) onto the foundation below z = 0
    contact::BoundaryCondition bc;
    bc.boundary = "back";
    bc.value = {contact::Expression(0.0), contact::Expression(0.0), contact::Expression(-0.1)};
    bcs.push_back(bc);
    contact::LinearElasticMaterial mat;
    mat.young = 1.0;
    mat.poisson = 0.3;
    return contact::assemble_elasticity(mesh, {{1, mat}}, contact::VectorExpression{0.0, 0.0, 0.0}, bcs);
  }
  for (const char* side : {"left", "right", "bottom", "top"}) {  // a membrane pushed onto a bowl
    contact::BoundaryCondition bc;
    bc.boundary = side;
    bc.value[0] = contact::Expression(0.0);
    bcs.push_back(bc);
  }
  return contact::assemble_laplace(mesh, {{1, 1.0}}, contact::Expression(-10.0), bcs);
}

/// Bounds of dof k of a node at p (not fixed).
inline std::pair<double, double> bounds(const Problem& p, const grid::Point& x, int k) {
  const double r2 = (x[0] - 0.5) * (x[0] - 0.5) + (x[1] - 0.5) * (x[1] - 0.5);
  if (!p.elasticity) return {-0.3 + 0.5 * r2, inf};
  if (k == 2 && x[2] == 0.0) return {-(0.02 + 0.2 * r2), inf};  // u_z ≥ −gap on the bottom face
  return {-inf, inf};
}

}  // namespace cmg::parallel::test
