// Library example: 2D Hertz contact of an elastic half disc (R = 1, E = 1,
// nu = 0.3, plane strain) pressed 0.02 onto a rigid plane, solved by TNNMG
// through contact::ContactProblem — the problem of data/hertz_cylinder.toml.
// Prints the figures `contactmg run` reports and checks p_max against Hertz,
// p0 = 2F/(pi a) with a = sqrt(4FR/(pi E*)) (Johnson, Contact Mechanics, 4.2).
#include <cmath>
#include <cstdio>
#include <string>

#include "contact/assembly.hh"
#include "contact/contact_problem.hh"
#include "grid/gmsh_reader.hh"

using namespace cmg;

int main(int argc, char** argv) {
  const std::string data = argc > 1 ? argv[1] : CONTACTMG_DATA_DIR;
  grid::MeshReadOptions read;
  read.parameters = {{"h", 0.2}, {"hc", 0.04}};
  grid::LoadedMesh loaded = grid::load_mesh(data + "/hertz_halfdisc.geo", read);
  const grid::GridHierarchy hierarchy(std::move(loaded.mesh), 3, loaded.projector.get());
  const int level = hierarchy.n_levels() - 1;
  const grid::Mesh& mesh = hierarchy.level(level);

  const double E = 1.0, nu = 0.3, R = 1.0;
  const std::map<int, contact::LinearElasticMaterial> materials{{mesh.material_names.at("body"), {E, nu}}};
  contact::BoundaryCondition top{"top",
                                 contact::BoundaryCondition::Kind::dirichlet,
                                 {contact::Expression(0.0), contact::Expression(-0.02), std::nullopt}};
  contact::ContactProblem problem(hierarchy, level, contact::assemble_elasticity(mesh, materials, {}, {top}));
  contact::ObstacleContactOptions on_plane{{"contact"}, {}};
  on_plane.signorini.search_distance = 0.3;
  problem.add_obstacle(contact::make_plane_obstacle({0, 0, 0}, {0, 1, 0}), on_plane);

  solver::BoxSolverOptions tnnmg;  // W(3,3) inside TNNMG
  tnnmg.tnnmg.linear.pre_smoothing = tnnmg.tnnmg.linear.post_smoothing = 3;
  tnnmg.tnnmg.linear.cycle_gamma = 2;
  contact::ContactSolveOptions stop;
  stop.tolerance = 1e-10;
  stop.max_iterations = 200;
  const contact::Solution s = problem.solve("tnnmg", tnnmg, stop);

  const contact::ContactSummary& c = *s.contact;
  const double F = std::fabs(c.total_force[1]), Estar = E / (1 - nu * nu);
  const double a = std::sqrt(4 * F * R / (M_PI * Estar)), p0 = 2 * F / (M_PI * a);
  std::printf("dofs %ld\niterations %d\nrate %.17g\nenergy %.17g\nactive_nodes %d\nmax_pressure %.17g\n",
              problem.n_dofs(), s.result.iterations, s.result.rate, s.energy, c.n_active, c.max_pressure);
  std::printf("force %.6g, Hertz a = %.4f, p0 = %.5f; p_max/p0 = %.4f, radius/a = %.3f\n", F, a, p0,
              c.max_pressure / p0, c.contact_radius / a);
  const bool ok = s.result.converged && std::fabs(c.max_pressure / p0 - 1) < 0.03;
  std::printf("%s\n", ok ? "PASSED" : "FAILED");
  return ok ? 0 : 1;
}
