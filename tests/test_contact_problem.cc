// contact/contact_problem: the contact pipeline as a library object.
//
// Asserted: the energy of a solution is the physical energy in any frame
// (a tilted plane rotates every contact node: the energy of the global
// displacement on the unrotated system equals Solution::energy and
// TransformedSystem::energy); every registered box solver reaches the same
// solution through one interface (agreement to 1e-7 in the energy norm);
// nested iteration through prolongate() starts closer and needs fewer
// iterations; data errors name the pair; and the lending constructors
// refuse temporaries at compile time.
#include <gtest/gtest.h>
#include <unistd.h>  // getpid

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <type_traits>

#include "contact/contact_problem.hh"
#include "contact/postprocess.hh"
#include "grid/gmsh_reader.hh"
#include "solver/loop_solver.hh"
#include "solver/operator.hh"
#include "test_contact_meshes.hh"

namespace cmg::contact {
namespace {

using solver::Matrix;
using solver::Vector;

// Lending constructors take lvalues only: a temporary would dangle.
static_assert(std::is_constructible_v<solver::BoxConstrainedProblem, const Matrix&, Vector, Vector, Vector, int>);
static_assert(!std::is_constructible_v<solver::BoxConstrainedProblem, Matrix, Vector, Vector, Vector, int>);
static_assert(!std::is_constructible_v<solver::BoxConstrainedProblem, Matrix&&, Vector, Vector, Vector>);
static_assert(std::is_constructible_v<solver::EnergyNorm, const Matrix&>);
static_assert(!std::is_constructible_v<solver::EnergyNorm, Matrix>);
static_assert(!std::is_constructible_v<solver::MatrixOperator, Matrix>);
static_assert(!std::is_constructible_v<solver::TruncatedOperator, Matrix, const solver::DofMask&>);
static_assert(!std::is_constructible_v<solver::TruncatedOperator, const Matrix&, solver::DofMask>);
static_assert(!std::is_constructible_v<solver::TNNMG, solver::BoxConstrainedProblem, std::vector<Matrix>>);
static_assert(std::is_constructible_v<solver::TNNMG, const solver::BoxConstrainedProblem&, std::vector<Matrix>>);
static_assert(!std::is_constructible_v<ContactProblem, grid::GridHierarchy, int, LinearSystem>);

const std::map<int, LinearElasticMaterial> materials{{1, {1.0, 0.3}}};

/// The unit square (tri3, 8×8 cells, refined `levels` times) pushed down by
/// 0.05 at its top onto a plane through (0, −0.01) tilted by `slope`.
struct TiltedPlane {
  explicit TiltedPlane(int levels, double slope = 0.3, grid::NodeOrdering ordering = grid::NodeOrdering::breadth_first)
      : hierarchy(test::structured_mesh(grid::CellType::tri3, 8), levels, nullptr,
                  grid::TetRefinement::shortest_diagonal, ordering),
        obstacle(make_plane_obstacle({0.0, -0.01, 0.0}, {slope, 1.0, 0.0})) {
    top.boundary = "top";
    top.value = {Expression(0.0), Expression(-0.05), std::nullopt};
  }
  LinearSystem assemble(int level) const { return assemble_elasticity(hierarchy.level(level), materials, {}, {top}); }
  std::unique_ptr<ContactProblem> problem(int level) const {
    auto p = std::make_unique<ContactProblem>(hierarchy, level, assemble(level));
    p->add_obstacle(obstacle, {{"bottom"}, {}});
    return p;
  }
  grid::GridHierarchy hierarchy;
  std::shared_ptr<const Obstacle> obstacle;
  BoundaryCondition top;
};

ContactSolveOptions tight() {
  ContactSolveOptions o;
  o.tolerance = 1e-12;
  o.max_iterations = 500;
  return o;
}

TEST(ContactProblem, EnergyIsPhysicalInEveryFrame) {
  const TiltedPlane tp(2);
  auto p = tp.problem(2);
  ASSERT_GT(p->system().obstacle_constraint()->n_rotated(), 0);
  const Solution s = p->solve("tnnmg", {}, tight());
  ASSERT_TRUE(s.result.converged) << s.result.reason;
  ASSERT_GT(s.contact->n_active, 0);
  const LinearSystem original = tp.assemble(2);
  const double physical = potential_energy(original, s.u);
  EXPECT_NEAR(s.energy, physical, 1e-12 * std::fabs(physical));
  EXPECT_NEAR(p->system().energy_of_global(s.u), physical, 1e-12 * std::fabs(physical));
  // The rotated system read with a global vector is the trap: not the energy.
  const double mixed = p->system().problem().energy(s.u) + original.energy_offset;
  EXPECT_GT(std::fabs(mixed - physical), 1e-6 * std::fabs(physical));
}

TEST(ContactProblem, EveryRegisteredSolverReachesTheSameSolution) {
  const TiltedPlane tp(1);  // small enough for projected GS alone
  auto p = tp.problem(1);
  const Solution ref = p->solve("tnnmg", {}, tight());
  ASSERT_TRUE(ref.result.converged);
  const LinearSystem original = tp.assemble(1);
  const solver::EnergyNorm norm(original.A);  // (tp.assemble(1).A would not compile: it would dangle)
  for (const std::string& name : solver::box_solver_names()) {
    ContactSolveOptions o = tight();
    o.tolerance = name == "pgs" ? 1e-11 : 1e-10;
    o.max_iterations = name == "pgs" ? 20000 : 500;
    o.reference = ref.u;
    const Solution s = p->solve(name, {}, o);
    EXPECT_TRUE(s.result.converged) << name << ": " << s.result.reason;
    EXPECT_LT(norm(s.u - ref.u), 1e-7 * norm(ref.u)) << name;
    EXPECT_LT(s.reference_error, 1e-7) << name;
    EXPECT_EQ(s.contact->n_active, ref.contact->n_active) << name;
    EXPECT_GE(s.result.history.back().error, 0.0) << name;  // the reference monitor ran
  }
  EXPECT_THROW(p->make_solver("newton"), std::invalid_argument);
}

// The refined levels' numbering (grid/node_ordering.hh) changes the order
// of the Gauß–Seidel sweeps, not the problem: the same energy, active set
// and contact force in either numbering.
TEST(ContactProblem, EitherNodeNumberingGivesTheSameSolution) {
  const TiltedPlane bfs(3), refinement(3, 0.3, grid::NodeOrdering::refinement);
  const Solution a = bfs.problem(3)->solve("tnnmg", {}, tight());
  const Solution b = refinement.problem(3)->solve("tnnmg", {}, tight());
  ASSERT_TRUE(a.result.converged && b.result.converged);
  EXPECT_NEAR(a.energy, b.energy, 1e-11 * std::fabs(b.energy));
  EXPECT_EQ(a.contact->n_active, b.contact->n_active);
  for (int c = 0; c < 2; ++c)
    EXPECT_NEAR(a.contact->total_force[c], b.contact->total_force[c], 1e-9 * std::fabs(b.contact->total_force[1]));
  EXPECT_LE(std::abs(a.result.iterations - b.result.iterations), 2);
  // The displacement is the same field: equal at every node, found by its
  // coordinates (both numberings refine alike, so the points are equal).
  const grid::Mesh &ma = bfs.hierarchy.level(3), &mb = refinement.hierarchy.level(3);
  std::map<grid::Point, int> node_of_b;
  for (int w = 0; w < mb.n_nodes(); ++w) node_of_b[mb.nodes[w]] = w;
  ASSERT_EQ(static_cast<int>(node_of_b.size()), ma.n_nodes());
  double diff = 0.0;
  bool renumbered = false;
  for (int v = 0; v < ma.n_nodes(); ++v) {
    const auto it = node_of_b.find(ma.nodes[v]);
    ASSERT_NE(it, node_of_b.end());
    renumbered = renumbered || it->second != v;
    for (int c = 0; c < 2; ++c) diff = std::max(diff, std::abs(a.u[2 * v + c] - b.u[2 * it->second + c]));
  }
  EXPECT_LT(diff, 1e-9 * b.u.lpNorm<Eigen::Infinity>());
  EXPECT_TRUE(renumbered);  // the numberings do differ
}

TEST(ContactProblem, NestedStartFromTheCoarserLevel) {
  const TiltedPlane tp(3);
  auto coarse = tp.problem(2);
  auto fine = tp.problem(3);
  const Solution sc = coarse->solve("tnnmg", {}, tight());
  ContactSolveOptions nested = tight();
  nested.initial = fine->prolongate(sc);
  const Solution from_zero = fine->solve("tnnmg", {}, tight());
  const Solution from_coarse = fine->solve("tnnmg", {}, nested);
  ASSERT_TRUE(from_zero.result.converged && from_coarse.result.converged);
  EXPECT_LT(from_coarse.result.iterations, from_zero.result.iterations);
  EXPECT_NEAR(from_coarse.energy, from_zero.energy, 1e-10 * std::fabs(from_zero.energy));
  // The start holds the Dirichlet data exactly.
  const LinearSystem s = tp.assemble(3);
  for (long i = 0; i < s.b.size(); ++i)
    if (s.fixed[i]) {
      EXPECT_EQ(nested.initial[i], s.dirichlet_values[i]);
    }
}

TEST(ContactProblem, DataErrorsNameThePair) {
  const TiltedPlane tp(1);
  ContactProblem p(tp.hierarchy, 1, tp.assemble(1));
  p.add_pair({"left", "right"});
  p.add_pair({"bottom", "no_such_boundary"});
  try {
    p.system();
    FAIL() << "no error";
  } catch (const ProblemDataError& e) {
    EXPECT_EQ(e.part(), ProblemPart::pair);
    EXPECT_EQ(e.index(), 1);
    EXPECT_NE(std::string(e.what()).find("pair 1 (bottom / no_such_boundary)"), std::string::npos) << e.what();
    EXPECT_NE(e.message().find("no_such_boundary"), std::string::npos) << e.message();
  }
  ContactProblem q(tp.hierarchy, 1, tp.assemble(1));
  PairOptions standard{"left", "right"};
  standard.mortar.basis = transfer::MultiplierBasis::standard;
  EXPECT_THROW(q.add_pair(standard), ProblemDataError);
}

TEST(ContactProblem, NegativeSearchDistancesAreErrorsNotContactSwitchedOff) {
  const TiltedPlane tp(1);
  ContactProblem p(tp.hierarchy, 1, tp.assemble(1));
  ObstacleContactOptions o{{"bottom"}, {}};
  o.signorini.search_distance = -0.3;
  p.add_obstacle(tp.obstacle, o);
  try {
    p.system();
    FAIL() << "no error";
  } catch (const ProblemDataError& e) {
    EXPECT_EQ(e.part(), ProblemPart::obstacle);
    EXPECT_NE(e.message().find("search distance"), std::string::npos) << e.message();
  }
  ContactProblem q(tp.hierarchy, 1, tp.assemble(1));
  PairOptions pair{"left", "right"};
  pair.mortar.search_distance = -0.3;
  q.add_pair(pair);
  try {
    q.system();
    FAIL() << "no error";
  } catch (const ProblemDataError& e) {
    EXPECT_EQ(e.part(), ProblemPart::pair);
    EXPECT_NE(e.message().find("search distance"), std::string::npos) << e.message();
  }
}

// A search distance shorter than the approach constrains only the contact
// nodes within it; the others must not pass into the obstacle silently. The
// plane lies 0.01 below the bottom at x = 0 and 0.06 at x = 1 (slope 0.05),
// and the top is pushed down by 0.05: with search distance 0.02 only the
// nodes at x < 0.2 are constrained and 11 of the others end up inside the
// plane, the deepest at x = 0.375 — an error naming the obstacle, the search
// distance and that node; with the default (every node) the same problem
// solves with no node inside.
TEST(ContactProblem, ContactNodesBeyondTheSearchDistanceThatPenetrateAreAnError) {
  const TiltedPlane tp(1, 0.05);
  ContactProblem p(tp.hierarchy, 1, tp.assemble(1));
  ObstacleContactOptions o{{"bottom"}, {}};
  o.signorini.search_distance = 0.02;
  p.add_obstacle(tp.obstacle, o);
  try {
    p.solve("tnnmg", {}, tight());
    FAIL() << "no error";
  } catch (const ProblemDataError& e) {
    EXPECT_EQ(e.part(), ProblemPart::obstacle);
    EXPECT_NE(e.message().find("lie inside the obstacle"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("after the solve 11 nodes"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("search distance 0.02 from the obstacle"), std::string::npos) << e.message();
    EXPECT_NE(e.message().find("at node 223 (0.375, 0, 0)"), std::string::npos) << e.message();
  }
  const Solution s = tp.problem(1)->solve("tnnmg", {}, tight());  // the default search distance: all nodes
  ASSERT_TRUE(s.result.converged);
  const grid::Mesh& m = tp.hierarchy.level(1);
  double deepest = 0.0;
  for (int q = 0; q < m.n_nodes(); ++q)
    deepest =
        std::min(deepest, tp.obstacle->distance({m.nodes[q][0] + s.u[2 * q], m.nodes[q][1] + s.u[2 * q + 1], 0.0}));
  EXPECT_GT(deepest, -1e-12);
  EXPECT_GT(s.n_active, 0);
}

TEST(ContactProblem, AFloatingBodyIsAnErrorNotASingularSolve) {
  const TiltedPlane tp(1);
  // Contact alone does not hold a body: without Dirichlet data it can slide.
  ContactProblem p(tp.hierarchy, 1, assemble_elasticity(tp.hierarchy.level(1), materials, {}, {}));
  p.add_obstacle(tp.obstacle, {{"bottom"}, {}});
  try {
    p.system();
    FAIL() << "no error";
  } catch (const ProblemDataError& e) {
    EXPECT_EQ(e.part(), ProblemPart::data);
    EXPECT_NE(e.message().find("floating"), std::string::npos) << e.message();
  }
}

// The obstacle problem -Δu = -10 on (-1,1)^2, u = 0 on the boundary, with
// a staircase obstacle u ≥ -0.4 (x < 0), -0.2 (x ≥ 0) that jumps on the grid
// line x = 0, on level 7 of one quad. The membrane lies on the obstacle
// across x = 0, so a node there on the wrong side by 1e-10 changes its
// bound by 0.2. The mesh from gmsh's built-in kernel (no SetFactory) and from
// OpenCASCADE must give the same discrete solution: refinement used to
// project midpoints of straight edges with the built-in kernel's iterative
// closest point and moved the node at x = 0 to x = -2.4e-10.
TEST(ContactProblem, DataJumpingOnAGridLineGivesTheSameSolutionWithEitherGmshKernel) {
  const auto dir = std::filesystem::temp_directory_path() / ("contactmg_test_problem_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  const std::string square =
      "Point(1) = {-1, -1, 0}; Point(2) = {1, -1, 0}; Point(3) = {1, 1, 0}; Point(4) = {-1, 1, 0};\n"
      "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4}; Line(4) = {4, 1};\n"
      "Curve Loop(1) = {1, 2, 3, 4}; Plane Surface(1) = {1};\n"
      "Transfinite Curve{1, 2, 3, 4} = 2; Transfinite Surface{1}; Recombine Surface{1};\n"
      "Physical Curve(\"boundary\", 1) = {1, 2, 3, 4}; Physical Surface(\"body\", 1) = {1};\n";
  std::map<std::pair<double, double>, double> solution[2];
  double energy[2];
  long active[2];
  for (int occ = 0; occ < 2; ++occ) {
    const auto file = dir / (occ ? "staircase_occ.geo" : "staircase_builtin.geo");
    std::ofstream(file) << (occ ? "SetFactory(\"OpenCASCADE\");\n" : "") << square;
    grid::LoadedMesh lm = grid::load_mesh(file.string());
    const grid::GridHierarchy h(lm.mesh, 7, lm.projector.get());
    BoundaryCondition zero;
    zero.boundary = "boundary";
    zero.value[0] = Expression(0.0);
    ContactProblem p(h, 7, assemble_laplace(h.level(7), {{1, 1.0}}, Expression(-10.0), {zero}));
    p.set_bounds(Expression("x < 0 ? -0.4 : -0.2"), std::nullopt);
    const Solution s = p.solve("tnnmg", {}, tight());
    ASSERT_TRUE(s.result.converged) << s.result.reason;
    energy[occ] = s.energy, active[occ] = s.n_active;
    const grid::Mesh& m = h.level(7);
    for (int v = 0; v < m.n_nodes(); ++v) solution[occ][{m.nodes[v][0], m.nodes[v][1]}] = s.u[v];
    // The membrane rests on the step at x = 0 (the bound of x ≥ 0).
    EXPECT_NEAR(solution[occ].at({0.0, 0.0}), -0.2, 1e-12) << (occ ? "OpenCASCADE" : "built-in kernel");
  }
  EXPECT_EQ(active[0], active[1]);
  EXPECT_NEAR(energy[0], energy[1], 1e-12 * std::abs(energy[1]));
  ASSERT_EQ(solution[0].size(), solution[1].size());
  int differ = 0;
  for (const auto& [x, u] : solution[1]) {
    const auto it = solution[0].find(x);
    if (it == solution[0].end() || std::abs(it->second - u) > 1e-9) ++differ;
  }
  EXPECT_EQ(differ, 0) << "nodes where the two kernels' solutions differ (or the node is missing)";
}

TEST(ContactProblem, DirichletDataOutsideTheObstaclesIsAnError) {
  // −Δu = −10 on the unit square, u = 0 on the boundary, u ≥ lower: with
  // lower > 0 somewhere on the boundary the constraint cannot hold there.
  const grid::GridHierarchy h(test::structured_mesh(grid::CellType::tri3, 8), 1);
  BoundaryCondition zero;
  zero.boundary = "bottom";
  zero.value[0] = Expression(0.0);
  const std::map<int, double> k{{1, 1.0}};
  ContactProblem ok(h, 1, assemble_laplace(h.level(1), k, Expression(-10.0), {zero}));
  ok.set_bounds(Expression("-0.01"), std::nullopt);
  EXPECT_NO_THROW(ok.system());
  ContactProblem bad(h, 1, assemble_laplace(h.level(1), k, Expression(-10.0), {zero}));
  bad.set_bounds(Expression("0.05 * x - 0.01"), std::nullopt);  // above 0 for x > 0.2
  try {
    bad.system();
    FAIL() << "no error";
  } catch (const ProblemDataError& e) {
    EXPECT_EQ(e.part(), ProblemPart::bounds);
    EXPECT_NE(e.message().find("below the lower obstacle"), std::string::npos) << e.message();
  }
  // An obstacle that is not a number somewhere (sqrt of a negative number
  // for x < 0.5) is named with its text and the first free node.
  ContactProblem nan(h, 1, assemble_laplace(h.level(1), k, Expression(-10.0), {zero}));
  nan.set_bounds(std::nullopt, Expression("sqrt(x - 0.5)"));
  try {
    nan.system();
    FAIL() << "no error";
  } catch (const ProblemDataError& e) {
    EXPECT_EQ(e.part(), ProblemPart::bounds);
    EXPECT_NE(e.message().find("the upper obstacle 'sqrt(x - 0.5)' is not a number at node"), std::string::npos)
        << e.message();
  }
}

}  // namespace
}  // namespace cmg::contact
