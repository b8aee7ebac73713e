// Hertz verification of the Signorini pipeline (DESIGN.md "Verification
// references"): an elastic half disc (2D, plane strain) or hemisphere (3D)
// of radius R = 1, E = 1, ν = 0.3, pressed onto the rigid plane through its
// lowest point by a prescribed displacement −δ of its flat top, solved with
// TNNMG on graded meshes (data/hertz_halfdisc.geo, data/hertz_hemisphere.geo)
// and nested iteration over the levels.
//
// From the discrete solution: F = the total contact force normal to the
// plane (per unit length in 2D), and with E* = E/(1−ν²) (rigid obstacle)
//   2D: a = sqrt(4FR/(πE*)),   p₀ = 2F/(πa);
//   3D: a = (3FR/(4E*))^(1/3), p₀ = 3F/(2πa²).
// Asserted on the finest level: max nodal pressure within 3 % (2D) / 5 %
// (3D) of p₀, contact radius within one contact-zone mesh size of a. Also:
// TNNMG, truncated monotone multigrid and projected block Gauß–Seidel reach
// the same solution (1e-8 in the energy norm) on a small level, and J never
// increases.
//
// Hertz assumes a half-space and a parabolic profile; at a/R ≈ 0.12 the
// converged discrete problem differs from it by about 0.5 % in p₀ and a (2D:
// p_max/p₀ → 1.0045, radius below a by ≈ 7e-4). The radius check therefore
// only holds while the contact mesh size exceeds that: up to level 5 in 2D
// (level 6, h_c = 6e-4, is 1.2 h_c off); the tests use level 4 (2D), 2 (3D).
//
// The rate study (levels, iterations, asymptotic energy-error rates of TNNMG
// with default and V(3,3) smoothing, from zero and nested) is disabled by
// default: --gtest_also_run_disabled_tests --gtest_filter='*Study*'; the
// number of levels can be raised with CONTACTMG_HERTZ_LEVELS_2D / _3D.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>

#include "grid/gmsh_reader.hh"
#include "solver/box_loop.hh"
#include "solver/monotone_multigrid.hh"
#include "solver/projected_gauss_seidel.hh"
#include "solver/tnnmg.hh"
#include "test_contact_pipeline.hh"

namespace cmg::contact {
namespace {

using solver::Vector;
using Kind = BoundaryCondition::Kind;
constexpr double pi = std::numbers::pi;

std::string data(const std::string& f) { return std::string(CONTACTMG_DATA_DIR) + "/" + f; }

struct HertzCase {
  int d = 2;
  std::string file;
  std::map<std::string, double> mesh_parameters;
  int refinements = 0;
  double delta = 0.0;  ///< prescribed approach of the top
};

constexpr double young = 1.0, poisson = 0.3, radius = 1.0;
const double e_star = young / (1.0 - poisson * poisson);

struct HertzValues {
  double a, p0;
};
HertzValues hertz(int d, double F) {
  if (d == 2) {
    const double a = std::sqrt(4 * F * radius / (pi * e_star));
    return {a, 2 * F / (pi * a)};
  }
  const double a = std::cbrt(3 * F * radius / (4 * e_star));
  return {a, 3 * F / (2 * pi * a * a)};
}

// The loaded mesh, its hierarchy and the problem data of one case.
class HertzProblem {
 public:
  explicit HertzProblem(const HertzCase& c)
      : c_(c), obstacle_(make_plane_obstacle({0, 0, 0}, c.d == 2 ? grid::Point{0, 1, 0} : grid::Point{0, 0, 1})) {
    grid::LoadedMesh lm = grid::load_mesh(data(c.file), {.parameters = c.mesh_parameters});
    h_ = std::make_unique<grid::GridHierarchy>(std::move(lm.mesh), c.refinements, lm.projector.get(),
                                               grid::TetRefinement::shortest_diagonal);
    BoundaryCondition top{"top", Kind::dirichlet, {}};
    for (int k = 0; k < c.d; ++k) top.value[k] = Expression(k == c.d - 1 ? -c.delta : 0.0);
    bcs_ = {top};
  }
  const grid::GridHierarchy& hierarchy() const { return *h_; }
  int d() const { return c_.d; }
  std::unique_ptr<test::ContactLevel> level(int l) const {
    return test::make_contact_level(*h_, l, materials_, {}, bcs_, {"contact"}, *obstacle_);
  }

 private:
  HertzCase c_;
  std::unique_ptr<Obstacle> obstacle_;
  std::unique_ptr<grid::GridHierarchy> h_;
  std::vector<BoundaryCondition> bcs_;
  std::map<int, LinearElasticMaterial> materials_{{1, {young, poisson}}};
};

// Largest edge of the contact facets with a node within `r` of the origin.
double contact_mesh_size(const grid::Mesh& m, double r) {
  const int tag = m.boundary_names.at("contact");
  const int npf = grid::nodes_per_facet(grid::facet_type(m.cell_type));
  auto dist = [](const grid::Point& a, const grid::Point& b) {
    return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
  };
  double h = 0;
  for (int f = 0; f < m.n_facets(); ++f) {
    if (m.facet_tag[f] != tag) continue;
    bool near = false;
    for (int k = 0; k < npf; ++k) near = near || dist(m.nodes[m.facet_node(f, k)], {0, 0, 0}) < r;
    if (!near) continue;
    for (int k = 0; k < npf; ++k)
      h = std::max(h, dist(m.nodes[m.facet_node(f, k)], m.nodes[m.facet_node(f, (k + 1) % npf)]));
  }
  return h;
}

struct LevelReport {
  long dofs = 0;
  int iterations = 0;
  double rate = 0, F = 0, a = 0, p0 = 0, p_max = 0, contact_radius = 0, h_contact = 0, seconds = 0;
  double radius_from_origin = 0;  ///< max distance of an active node from the origin
  int n_active = 0;
  long energy_increases = 0;
};

LevelReport report(const test::ContactLevel& lev, const Vector& x, const solver::BoxSolveResult& r, double seconds) {
  const int d = lev.d();
  const ContactSummary s = lev.summary(x);
  LevelReport o;
  o.dofs = lev.n_dofs();
  o.iterations = r.iterations;
  o.rate = r.rate;
  o.F = s.total_force[d - 1];
  const HertzValues hz = hertz(d, o.F);
  o.a = hz.a;
  o.p0 = hz.p0;
  o.p_max = s.max_pressure;
  o.contact_radius = s.contact_radius;
  for (std::size_t k = 0; k < s.active.size(); ++k)
    if (s.active[k]) {
      const grid::Point& x = lev.mesh->nodes[lev.contact->nodes()[k].node];
      o.radius_from_origin = std::max(o.radius_from_origin, std::hypot(x[0], d == 2 ? 0.0 : x[1]));
    }
  o.h_contact = contact_mesh_size(*lev.mesh, 1.5 * hz.a);
  o.n_active = s.n_active;
  o.energy_increases = r.energy_increases;
  o.seconds = seconds;
  return o;
}

void print_header() {
  std::printf("%5s %9s %5s %7s %10s %8s %8s %8s %8s %8s %7s %6s %7s\n", "level", "dofs", "its", "rate", "F", "a",
              "radius", "r_orig", "h_c", "p_max", "p0", "p/p0", "s");
}
void print(int l, const LevelReport& o) {
  std::printf("%5d %9ld %5d %7.3f %10.4e %8.5f %8.5f %8.5f %8.5f %8.5f %7.5f %6.4f %7.2f\n", l, o.dofs, o.iterations,
              o.rate, o.F, o.a, o.contact_radius, o.radius_from_origin, o.h_contact, o.p_max, o.p0, o.p_max / o.p0,
              o.seconds);
  std::fflush(stdout);
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Nested iteration over all levels with TNNMG; returns the finest report.
LevelReport solve_nested(const HertzProblem& hp, double tolerance) {
  print_header();
  std::unique_ptr<test::ContactLevel> prev;
  Vector x_prev;
  LevelReport last;
  for (int l = 0; l < hp.hierarchy().n_levels(); ++l) {
    const auto t0 = std::chrono::steady_clock::now();
    auto lev = hp.level(l);
    Vector x = prev ? test::prolongate_solution(hp.hierarchy(), *prev, *lev, x_prev) : Vector::Zero(lev->n_dofs());
    solver::TNNMG tn(*lev->problem, lev->P);
    solver::BoxLoopOptions o;
    o.loop.max_iterations = 200;
    o.loop.tolerance = tolerance;
    o.loop.relative_to_iterate = true;
    const auto r = solve_box_loop(tn, *lev->problem, x, o);
    EXPECT_TRUE(r.converged) << "level " << l << ": " << r.reason;
    EXPECT_EQ(r.energy_increases, 0) << "level " << l;
    last = report(*lev, x, r, seconds_since(t0));
    print(l, last);
    prev = std::move(lev);
    x_prev = std::move(x);
  }
  return last;
}

void expect_hertz(const LevelReport& o, double pressure_tolerance) {
  EXPECT_NEAR(o.p_max / o.p0, 1.0, pressure_tolerance);
  EXPECT_NEAR(o.contact_radius, o.a, o.h_contact);
  EXPECT_GT(o.a, 0.09);
  EXPECT_LT(o.a, 0.16);
}

const HertzCase case_2d{2, "hertz_halfdisc.geo", {{"h", 0.2}, {"hc", 0.04}}, 4, 0.02};
const HertzCase case_3d{3, "hertz_hemisphere.geo", {{"h", 0.4}, {"hc", 0.06}}, 2, 0.02};

TEST(Hertz, TwoDimensionalCylinder) {
  const HertzProblem hp(case_2d);
  const LevelReport o = solve_nested(hp, 1e-10);
  expect_hertz(o, 0.03);
}

TEST(Hertz, ThreeDimensionalSphere) {
  const HertzProblem hp(case_3d);
  const LevelReport o = solve_nested(hp, 1e-10);
  expect_hertz(o, 0.05);
}

// TNNMG, truncated monotone multigrid and projected block GS (run to
// convergence) on the same small problem.
void expect_solvers_agree(const HertzCase& c) {
  const HertzProblem hp(c);
  const auto lev = hp.level(hp.hierarchy().n_levels() - 1);
  const auto& p = *lev->problem;
  const solver::EnergyNorm norm(p.matrix());
  struct Run {
    std::string name;
    std::unique_ptr<solver::IterationStep> step;
    int max_iterations;
  };
  std::vector<Run> runs;
  runs.push_back({"TNNMG", std::make_unique<solver::TNNMG>(p, lev->P), 100});
  runs.push_back({"TMMG", std::make_unique<solver::TruncatedMonotoneMultigrid>(p, lev->P), 2000});
  runs.push_back({"PGS", std::make_unique<solver::ProjectedBlockGaussSeidel>(p), 200000});
  Vector x_ref;
  std::printf("%-6s %9s %7s %10s %7s %10s %9s\n", "solver", "dofs", "its", "mean rate", "s", "rel. diff", "converged");
  for (auto& run : runs) {
    const auto t0 = std::chrono::steady_clock::now();
    Vector x = Vector::Zero(lev->n_dofs());
    solver::BoxLoopOptions o;
    o.loop.max_iterations = run.max_iterations;
    o.loop.tolerance = 1e-14;
    o.loop.relative_to_iterate = true;
    const auto r = solve_box_loop(*run.step, p, x, o);
    EXPECT_EQ(r.energy_increases, 0) << run.name;
    EXPECT_EQ(p.infeasibility(x), 0.0) << run.name;
    if (x_ref.size() == 0) {
      EXPECT_TRUE(r.converged) << run.name << ": " << r.reason;
      x_ref = x;
    }
    const double diff = norm(x - x_ref) / norm(x_ref);
    // The mean rate of the correction norms over the run (the asymptotic
    // one of PGS is spoilt by round-off once it has converged).
    const double mean_rate = std::pow(r.final_norm / r.initial_norm, 1.0 / std::max(1, r.iterations - 1));
    std::printf("%-6s %9ld %7d %10.4f %7.2f %10.2e %9s\n", run.name.c_str(), lev->n_dofs(), r.iterations, mean_rate,
                seconds_since(t0), diff, r.converged ? "yes" : "no");
    EXPECT_LT(diff, 1e-8) << run.name << " after " << r.iterations << " iterations: " << r.reason;
    EXPECT_EQ(lev->summary(x).n_active, lev->summary(x_ref).n_active) << run.name;
  }
}

TEST(Hertz, SolversAgree2D) {
  HertzCase c = case_2d;
  c.refinements = 1;
  expect_solvers_agree(c);
}

TEST(Hertz, SolversAgree3D) {
  HertzCase c = case_3d;
  c.mesh_parameters = {{"h", 0.5}, {"hc", 0.15}};
  c.refinements = 1;
  expect_solvers_agree(c);
}

// Rate study: per level a reference solution (TNNMG to round-off), then
// TNNMG with the default options and with V(3,3) (3 nonlinear pre- and 3
// post-smoothing sweeps, the inner linear V-cycle at its default), each from
// zero and nested (prolongated level l−1 reference). Iterations are counted
// until ‖x − x*‖_A ≤ 1e-8 ‖x*‖_A; the rate is the asymptotic energy-error rate.
int levels_from_env(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

void rate_study(HertzCase c, int n_levels) {
  c.refinements = n_levels - 1;
  const HertzProblem hp(c);
  solver::TnnmgOptions v33;
  v33.pre_smoothing = v33.post_smoothing = 3;
  const std::pair<const char*, solver::TnnmgOptions> configs[2] = {{"default", {}}, {"V(3,3)", v33}};
  std::printf("%5s %9s %7s %8s %8s %6s | %-17s %-17s | %-17s %-17s\n", "level", "dofs", "p/p0", "r-a/h_c", "r0-a/h_c",
              "active", "default zero", "default nested", "V(3,3) zero", "V(3,3) nested");
  std::printf("%5s %9s %7s %8s %8s %6s | %-17s %-17s | %-17s %-17s\n", "", "", "", "", "", "", "its  rate   s",
              "its  rate   s", "its  rate   s", "its  rate   s");
  std::unique_ptr<test::ContactLevel> prev;
  Vector x_prev;
  for (int l = 0; l < hp.hierarchy().n_levels(); ++l) {
    auto lev = hp.level(l);
    const auto& p = *lev->problem;
    const Vector x_nested =
        prev ? test::prolongate_solution(hp.hierarchy(), *prev, *lev, x_prev) : Vector::Zero(lev->n_dofs());
    Vector x_ref = x_nested;
    {
      solver::TNNMG tn(p, lev->P);
      solver::BoxLoopOptions o;
      o.loop.max_iterations = 60;
      o.loop.tolerance = 1e-14;
      o.loop.relative_to_iterate = true;
      const auto r = solve_box_loop(tn, p, x_ref, o);
      EXPECT_EQ(r.energy_increases, 0);
    }
    const solver::EnergyNorm norm(p.matrix());
    const double ref_norm = norm(x_ref);
    const LevelReport rep = report(*lev, x_ref, {}, 0.0);
    std::printf("%5d %9ld %7.4f %8.3f %8.3f %6d |", l, lev->n_dofs(), rep.p_max / rep.p0,
                (rep.contact_radius - rep.a) / rep.h_contact, (rep.radius_from_origin - rep.a) / rep.h_contact,
                rep.n_active);
    for (const auto& [name, opt] : configs) {
      for (int nested = 0; nested < 2; ++nested) {
        if (nested && l == 0) {
          std::printf(" %-17s", "-");
          continue;
        }
        const auto t0 = std::chrono::steady_clock::now();
        solver::TNNMG tn(p, lev->P, opt);
        Vector x = nested ? x_nested : Vector::Zero(lev->n_dofs());
        solver::BoxLoopOptions o;
        o.loop.max_iterations = 300;
        o.loop.tolerance = 1e-11;
        o.loop.relative_to_iterate = true;
        o.reference = &x_ref;
        const auto r = solve_box_loop(tn, p, x, o);
        const double sec = seconds_since(t0);
        EXPECT_EQ(r.energy_increases, 0) << name << " level " << l;
        int its = -1;
        for (const auto& h : r.history)
          if (h.error <= 1e-8 * ref_norm) {
            its = h.iteration;
            break;
          }
        std::printf(" %3d %6.3f %6.2f", its, r.error_rate, sec);
      }
      std::printf(" |");
    }
    std::printf("\n");
    std::fflush(stdout);
    prev = std::move(lev);
    x_prev = std::move(x_ref);
  }
}

TEST(HertzStudy, DISABLED_Rates2D) { rate_study(case_2d, levels_from_env("CONTACTMG_HERTZ_LEVELS_2D", 7)); }
TEST(HertzStudy, DISABLED_Rates3D) { rate_study(case_3d, levels_from_env("CONTACTMG_HERTZ_LEVELS_3D", 4)); }

}  // namespace
}  // namespace cmg::contact
