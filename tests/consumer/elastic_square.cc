// A user's own program against the whole installed ContactMG (grid, contact,
// solver): a hand-made mesh of a 2x1 plate (two triangles, plane strain),
// clamped on the left and pulled on the right, assembled by contact/ and
// solved by CHOLMOD through solver/; then Hertz's formulas of contact/hertz.hh.
// Checks: the right edge moves right, the energy at the solution is
// negative (−½ fᵀu), and a, p₀ match their closed forms.
#include <cmath>
#include <cstdio>
#include <numbers>

#include "contact/assembly.hh"
#include "contact/hertz.hh"
#include "solver/direct_solver.hh"

int main() {
  cmg::grid::Mesh mesh;
  mesh.dim = 2;
  mesh.cell_type = cmg::grid::CellType::tri3;
  mesh.nodes = {{0, 0, 0}, {2, 0, 0}, {2, 1, 0}, {0, 1, 0}};
  mesh.cells = {0, 1, 2, 0, 2, 3};
  mesh.cell_material = {1, 1};
  mesh.facets = {1, 2, 3, 0};
  mesh.facet_tag = {2, 1};
  mesh.boundary_names = {{"left", 1}, {"right", 2}};

  using Kind = cmg::contact::BoundaryCondition::Kind;
  cmg::contact::BoundaryCondition left{"left", Kind::dirichlet, {}}, right{"right", Kind::neumann, {}};
  left.value[0] = left.value[1] = cmg::contact::Expression(0.0);
  right.value[0] = cmg::contact::Expression(0.01);
  const auto sys = cmg::contact::assemble_elasticity(mesh, {{1, {1.0, 0.3}}}, {}, {left, right});

  cmg::solver::DirectSolver direct;
  if (!direct.compute(sys.A)) return std::printf("elastic_square: %s\n", direct.error().c_str()), 1;
  cmg::solver::Vector u;
  direct.solve(sys.b, u);
  const double energy = 0.5 * u.dot(sys.A * u) - sys.b.dot(u) + sys.energy_offset;
  std::printf("elastic_square: u_x right = %.4e, %.4e, energy %.4e\n", u[2], u[4], energy);

  const double e_star = cmg::contact::effective_modulus(1.0, 0.3), F = 0.01, R = 1.0;
  const auto h = cmg::contact::hertz_solution(3, F, R, e_star);
  const double a = std::cbrt(3 * F * R / (4 * e_star));
  const bool hertz_ok = std::fabs(h.a - a) < 1e-14 && std::fabs(h.p0 - 3 * F / (2 * std::numbers::pi * a * a)) < 1e-12;
  std::printf("elastic_square: Hertz a = %.6f, p0 = %.6f\n", h.a, h.p0);
  return u[2] > 0 && u[4] > 0 && energy < 0 && hertz_ok ? 0 : 1;
}
