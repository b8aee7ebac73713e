// The box-constrained problems of the MPI tests of TNNMG and its competitors:
// a membrane pushed onto a bowl (scalar, tri3/quad4) and a 3D elastic body
// pressed onto a curved rigid foundation (a box on u_z at the bottom face,
// tet4/hex8), assembled on any mesh (serial or a rank's local one); the
// serial solution by a named box solver, the same problem distributed, and
// the comparison of a distributed solution with the serial one.
#pragma once

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "contact/assembly.hh"
#include "grid/grid_hierarchy.hh"
#include "grid/mesh.hh"
#include "mpi/parallel_test_support.hh"
#include "parallel/distributed_system.hh"
#include "solver/block_structure.hh"
#include "solver/box_solver.hh"
#include "test_contact_meshes.hh"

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

/// The problem on the serial hierarchy, solved by `solver` ("tnnmg",
/// "pdas-cholmod", ...) to `tolerance`.
struct SerialSolution {
  grid::GridHierarchy hierarchy;
  contact::LinearSystem system;
  solver::Vector lower, upper, u;
  int iterations = 0;
};

inline SerialSolution serial_solution(const Problem& p, const std::string& solver_name, double tolerance) {
  const grid::Mesh coarse = contact::test::structured_mesh(p.type, p.n, 0.2);
  SerialSolution out{grid::GridHierarchy(coarse, p.refinements, nullptr, grid::TetRefinement::shortest_diagonal,
                                         grid::NodeOrdering::refinement),
                     {},
                     {},
                     {},
                     {}};
  out.system = assemble(p, out.hierarchy.finest());
  const contact::LinearSystem& s = out.system;
  const int d = s.block_size;
  out.lower.resize(s.b.size());
  out.upper.resize(s.b.size());
  for (long i = 0; i < s.b.size(); ++i) {
    const auto [l, u] = bounds(p, out.hierarchy.finest().nodes[i / d], static_cast<int>(i % d));
    out.lower[i] = s.fixed[i] ? s.dirichlet_values[i] : l;
    out.upper[i] = s.fixed[i] ? s.dirichlet_values[i] : u;
  }
  const solver::BoxConstrainedProblem problem(s.A, s.b, out.lower, out.upper, d);
  std::vector<solver::Matrix> Ps;
  for (int l = 1; l < out.hierarchy.n_levels(); ++l)
    Ps.push_back(solver::expand_blocks(out.hierarchy.prolongation(l), d));
  auto box = solver::make_box_solver(solver_name, problem, Ps);
  out.u = solver::Vector::Zero(s.b.size());
  solver::BoxLoopOptions bo;
  bo.loop.tolerance = tolerance;
  const solver::BoxSolveResult r = box->solve(out.u, bo);
  if (!r.converged) throw std::runtime_error("serial " + solver_name + " did not converge: " + r.reason);
  out.iterations = r.iterations;
  return out;
}

/// The problem on a distributed hierarchy of the same coarse mesh (collective).
struct DistributedProblem {
  DistributedGridHierarchy hierarchy;
  DistributedLinearSystem system;
  std::vector<double> lower, upper;
};

inline std::unique_ptr<DistributedProblem> distributed_problem(const Problem& p) {
  auto out = std::unique_ptr<DistributedProblem>(new DistributedProblem{
      DistributedGridHierarchy(MPI_COMM_WORLD, contact::test::structured_mesh(p.type, p.n, 0.2), p.refinements),
      {},
      {},
      {}});
  const DistributedLevel& fine = out->hierarchy.finest();
  out->system = distribute(out->hierarchy, out->hierarchy.n_levels() - 1, assemble(p, fine.mesh));
  const DistributedLinearSystem& sys = out->system;
  const int d = sys.block_size;
  const PetscInt owned = static_cast<PetscInt>(fine.n_owned_nodes) * d;
  out->lower.resize(owned);
  out->upper.resize(owned);
  const PetscScalar* b = nullptr;
  CMG_PETSC_CALL(VecGetArrayRead(sys.b, &b));
  for (PetscInt i = 0; i < owned; ++i) {
    const auto [l, up] = bounds(p, fine.mesh.nodes[i / d], static_cast<int>(i % d));
    out->lower[i] = sys.fixed[i] ? b[i] : l;
    out->upper[i] = sys.fixed[i] ? b[i] : up;
  }
  CMG_PETSC_CALL(VecRestoreArrayRead(sys.b, &b));
  return out;
}

struct Agreement {
  double energy_norm_difference = 0.0;  ///< ‖u − x‖_A / ‖u‖_A
  long active_serial = 0, active_parallel = 0;
};

/// The distributed solution x against the serial u (collective; the figures
/// on rank 0 only). Refinement may place a quad's centre an ulp apart from
/// the serial one, and the bound with it: active to 1e-12, not exactly.
inline Agreement agreement(const DistributedProblem& dp, Vec x, const SerialSolution& serial) {
  const int d = dp.system.block_size;
  std::vector<double> x_all;
  std::vector<grid::Point> xyz;
  gather_nodal(dp.hierarchy, dp.hierarchy.n_levels() - 1, owned_values(x), d, x_all, xyz);
  Agreement a;
  if (dp.hierarchy.rank() != 0) return a;
  const std::vector<int> at = match_nodes(xyz, serial.hierarchy.finest().nodes);
  const contact::LinearSystem& s = serial.system;
  solver::Vector e = serial.u;
  for (std::size_t v = 0; v < at.size(); ++v)
    for (int k = 0; k < d; ++k) {
      const long i = static_cast<long>(at[v]) * d + k;
      e[i] -= x_all[v * d + k];
      if (!s.fixed[i] && std::isfinite(serial.lower[i])) {
        a.active_serial += serial.u[i] - serial.lower[i] <= 1e-12;
        a.active_parallel += x_all[v * d + k] - serial.lower[i] <= 1e-12;
      }
    }
  a.energy_norm_difference = std::sqrt(e.dot(s.A * e) / serial.u.dot(s.A * serial.u));
  return a;
}

}  // namespace cmg::parallel::test
