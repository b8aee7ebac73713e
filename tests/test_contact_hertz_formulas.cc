// contact/hertz.hh: Hertz's a and p₀ against numbers worked by hand, the
// effective modulus and radius, the refusal of meaningless input, and the
// comparison of a contact summary (normal force, mesh size at the contact
// zone) on a small hand-made surface.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

#include "contact/hertz.hh"

namespace cmg::contact {
namespace {

constexpr double pi = std::numbers::pi;
constexpr double inf = std::numeric_limits<double>::infinity();

TEST(HertzFormulas, ThreeDimensionalClosedForm) {
  // F = 4/3, R = 1, E* = 1: a³ = 3·(4/3)/4 = 1, p₀ = 3·(4/3)/(2π) = 2/π.
  const HertzSolution h = hertz_solution(3, 4.0 / 3.0, 1.0, 1.0);
  EXPECT_NEAR(h.a, 1.0, 1e-15);
  EXPECT_NEAR(h.p0, 2.0 / pi, 1e-15);
  // The pressure p₀ sqrt(1 − r²/a²) integrates to F: (2/3) π a² p₀ = F.
  const HertzSolution g = hertz_solution(3, 0.01, 2.0, 1.0 / (1.0 - 0.09));
  EXPECT_NEAR(2.0 / 3.0 * pi * g.a * g.a * g.p0, 0.01, 1e-16);
}

TEST(HertzFormulas, TwoDimensionalClosedForm) {
  // F = π/4, R = 1, E* = 1: a² = 4·(π/4)/π = 1, p₀ = 2(π/4)/π = 1/2.
  const HertzSolution h = hertz_solution(2, pi / 4.0, 1.0, 1.0);
  EXPECT_NEAR(h.a, 1.0, 1e-15);
  EXPECT_NEAR(h.p0, 0.5, 1e-15);
  // p₀ sqrt(1 − x²/a²) over (−a, a) integrates to F: (π/2) a p₀ = F.
  const HertzSolution g = hertz_solution(2, 0.02, 1.0, 1.0 / 0.91);
  EXPECT_NEAR(pi / 2.0 * g.a * g.p0, 0.02, 1e-16);
}

TEST(HertzFormulas, EffectiveModulusAndRadius) {
  EXPECT_DOUBLE_EQ(effective_modulus(1.0, 0.3), 1.0 / 0.91);
  EXPECT_DOUBLE_EQ(effective_modulus(1.0, 0.3, 1.0, 0.3), 1.0 / 1.82);
  EXPECT_DOUBLE_EQ(effective_modulus(2.0, 0.0, inf, 0.45), 2.0);
  EXPECT_DOUBLE_EQ(effective_radius(1.0), 1.0);
  EXPECT_DOUBLE_EQ(effective_radius(1.0, 1.0), 0.5);
  EXPECT_DOUBLE_EQ(effective_radius(2.0, 3.0), 1.2);
}

TEST(HertzFormulas, RefusesMeaninglessInput) {
  EXPECT_THROW(hertz_solution(1, 1.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(hertz_solution(3, -1.0, 1.0, 1.0), std::invalid_argument);
  EXPECT_THROW(hertz_solution(3, 1.0, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(hertz_solution(3, 1.0, 1.0, -1.0), std::invalid_argument);
  EXPECT_THROW(effective_modulus(1.0, 0.5), std::invalid_argument);
  EXPECT_THROW(effective_modulus(0.0, 0.3), std::invalid_argument);
  EXPECT_THROW(effective_radius(1.0, -2.0), std::invalid_argument);
  const HertzSolution zero = hertz_solution(3, 0.0, 1.0, 1.0);
  EXPECT_EQ(zero.a, 0.0);
  EXPECT_EQ(zero.p0, 0.0);
}

// A 2D body whose bottom is the line y = 0 with nodes at x = 0, 0.1, 0.3,
// 0.6 (facets 0.1, 0.2, 0.3 long); nodes 0 and 1 active, pressed by a plane
// with constraint normal (0, −1).
TEST(HertzFormulas, ComparisonOfASummary) {
  grid::Mesh mesh;
  mesh.dim = 2;
  mesh.cell_type = grid::CellType::tri3;
  mesh.nodes = {{0, 0, 0}, {0.1, 0, 0}, {0.3, 0, 0}, {0.6, 0, 0}, {0, 1, 0}};
  mesh.cells = {0, 1, 4, 1, 2, 4, 2, 3, 4};
  mesh.cell_material = {1, 1, 1};
  mesh.facets = {1, 0, 2, 1, 3, 2};
  mesh.facet_tag = {1, 1, 1};
  ContactSummary s;
  s.n_contact_nodes = 4;
  s.active = {1, 1, 0, 0};
  s.pressure = {0.2, 0.1, 0, 0};
  s.gap = {0, 0, 0.01, 0.02};
  s.n_active = 2;
  s.max_pressure = 0.2;
  s.contact_radius = 0.1;
  s.total_force = {0.003, 0.04, 0};  // a tangential part, which F leaves out
  s.mean_normal = {0, -1, 0};
  const HertzComparison c = compare_with_hertz(s, mesh, {0, 1, 2, 3}, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(c.force, 0.04);
  const HertzSolution h = hertz_solution(2, 0.04, 1.0, 1.0);
  EXPECT_DOUBLE_EQ(c.hertz.a, h.a);
  EXPECT_DOUBLE_EQ(c.pressure_ratio(), 0.2 / h.p0);
  EXPECT_DOUBLE_EQ(c.radius_ratio(), 0.1 / h.a);
  EXPECT_DOUBLE_EQ(c.mesh_size, 0.2);  // the facets touching nodes 0 and 1; not the 0.3 one
  EXPECT_THROW(compare_with_hertz(s, mesh, {0, 1}, 1.0, 1.0), std::invalid_argument);
}

}  // namespace
}  // namespace cmg::contact
