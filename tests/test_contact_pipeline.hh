// The one-body Signorini problems of the contact tests, through the
// library's ContactProblem (contact/contact_problem.hh): one level of a grid
// hierarchy with its assembled system and a rigid obstacle, exposing what
// the solver tests need (the box problem, the prolongations in solver
// coordinates, the constraint set) and the contact quantities of a solution
// given in solver coordinates.
#pragma once

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "contact/assembly.hh"
#include "contact/contact_problem.hh"
#include "contact/obstacle.hh"
#include "grid/grid_hierarchy.hh"

namespace cmg::contact::test {

struct ContactLevel {
  std::unique_ptr<ContactProblem> cp;
  const grid::Mesh* mesh = nullptr;
  int level = 0;
  const SignoriniContact* contact = nullptr;
  const solver::BoxConstrainedProblem* problem = nullptr;
  std::vector<solver::Matrix> P;  ///< P_1..P_level in solver coordinates (a copy, for the solvers to own)

  const TransformedSystem& system() const { return cp->system(); }
  int d() const { return cp->block_size(); }
  long n_dofs() const { return cp->n_dofs(); }
  solver::Vector global(const solver::Vector& x_local) const { return system().to_global(x_local); }
  solver::Vector residual(const solver::Vector& x_local) const {
    solver::Vector r;
    problem->residual(x_local, r);
    return r;
  }
  ContactSummary summary(const solver::Vector& x_local, double active_tolerance = 0.0) const {
    return summarize_contact(*contact, *mesh, x_local, residual(x_local), active_tolerance);
  }
};

/// Levels 0..l of `h` carry the multigrid hierarchy of level l.
inline std::unique_ptr<ContactLevel> make_contact_level(const grid::GridHierarchy& h, int l,
                                                        const std::map<int, LinearElasticMaterial>& materials,
                                                        const VectorExpression& body_force,
                                                        const std::vector<BoundaryCondition>& bcs,
                                                        const std::vector<std::string>& contact_boundaries,
                                                        const Obstacle& obstacle,
                                                        const SignoriniOptions& options = {}) {
  auto c = std::make_unique<ContactLevel>();
  c->cp = std::make_unique<ContactProblem>(h, l, assemble_elasticity(h.level(l), materials, body_force, bcs));
  // The caller keeps the obstacle alive: share it without ownership.
  c->cp->add_obstacle(std::shared_ptr<const Obstacle>(&obstacle, [](const Obstacle*) {}),
                      {contact_boundaries, options});
  c->mesh = &h.level(l);
  c->level = l;
  c->contact = c->cp->system().obstacle_constraint();
  c->problem = &c->cp->system().problem();
  c->P = c->cp->system().prolongations();
  return c;
}

/// Nested iteration: the level-(l−1) local solution, prolongated in global
/// coordinates and turned into level-l local coordinates.
inline solver::Vector prolongate_solution(const grid::GridHierarchy&, const ContactLevel& coarse,
                                          const ContactLevel& fine, const solver::Vector& x_coarse_local) {
  Solution s;
  s.level = coarse.level;
  s.u = coarse.global(x_coarse_local);
  return fine.system().to_solver(fine.cp->prolongate(s));
}

}  // namespace cmg::contact::test
