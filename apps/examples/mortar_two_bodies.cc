// Library example: 2D Hertz contact of two elastic half discs (R1 = R2 = 1,
// E = 1, nu = 0.3, plane strain) meshed independently, coupled by the dual
// mortar projection, solved by TNNMG through contact::ContactProblem — the
// problem of data/hertz_two_cylinders.toml. Checks p_max against Hertz with
// 1/R = 1/R1 + 1/R2 and 1/E* = 2 (1 − nu²)/E: p0 = 2F/(pi a), a = sqrt(4FR/(pi E*)).
#include <cmath>
#include <cstdio>
#include <string>

#include "contact/assembly.hh"
#include "contact/contact_problem.hh"
#include "grid/gmsh_reader.hh"

using namespace cmg;

int main(int argc, char** argv) {
  const std::string data = argc > 1 ? argv[1] : CONTACTMG_DATA_DIR;
  grid::LoadedMesh loaded = grid::load_mesh(data + "/hertz_two_cylinders.geo");
  const grid::GridHierarchy hierarchy(std::move(loaded.mesh), 3, loaded.projector.get());
  const int level = hierarchy.n_levels() - 1;
  const grid::Mesh& mesh = hierarchy.level(level);

  const double E = 1.0, nu = 0.3, R = 0.5;
  std::map<int, contact::LinearElasticMaterial> materials;
  for (int id : mesh.cell_material) materials[id] = {E, nu};
  using Kind = contact::BoundaryCondition::Kind;
  const contact::Expression zero(0.0);
  const std::vector<contact::BoundaryCondition> bcs{
      {"upper_top", Kind::dirichlet, {zero, contact::Expression(-0.02), std::nullopt}},
      {"lower_bottom", Kind::dirichlet, {zero, zero, std::nullopt}}};
  contact::ContactProblem problem(hierarchy, level, contact::assemble_elasticity(mesh, materials, {}, bcs));
  contact::PairOptions pair{"upper_contact", "lower_contact"};  // the finer side is the slave
  pair.mortar.search_distance = 0.2;
  problem.add_pair(pair);

  solver::BoxSolverOptions tnnmg;  // two CG steps preconditioned by V(3,3) per iteration
  tnnmg.tnnmg.linear.pre_smoothing = tnnmg.tnnmg.linear.post_smoothing = 3;
  tnnmg.tnnmg.linear_correction = solver::TnnmgOptions::LinearCorrection::pcg;
  tnnmg.tnnmg.linear_cycles = 2;
  contact::ContactSolveOptions stop;
  stop.tolerance = 1e-10;
  stop.max_iterations = 200;
  const contact::Solution s = problem.solve("tnnmg", tnnmg, stop);

  const contact::ContactSummary& c = *s.contact;
  const double F = std::fabs(c.total_force[1]), Estar = E / (2 * (1 - nu * nu));
  const double a = std::sqrt(4 * F * R / (M_PI * Estar)), p0 = 2 * F / (M_PI * a);
  std::printf("dofs %ld\niterations %d\nrate %.17g\nenergy %.17g\nactive_nodes %d\nmax_pressure %.17g\n",
              problem.n_dofs(), s.result.iterations, s.result.rate, s.energy, c.n_active, c.max_pressure);
  std::printf("force %.6g, Hertz a = %.4f, p0 = %.5f; p_max/p0 = %.4f\n", F, a, p0, c.max_pressure / p0);
  const bool ok = s.result.converged && std::fabs(c.max_pressure / p0 - 1) < 0.03;
  std::printf("%s\n", ok ? "PASSED" : "FAILED");
  return ok ? 0 : 1;
}
