#include "contact/hertz.hh"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace cmg::contact {
namespace {

void check_material(double young, double poisson, const char* which) {
  if (!(young > 0.0))
    throw std::invalid_argument(
        fmt::format("Hertz: Young's modulus of the {} body must be positive, got {}", which, young));
  if (std::isinf(young)) return;  // rigid: ν does not enter
  if (!(poisson > -1.0 && poisson < 0.5))
    throw std::invalid_argument(
        fmt::format("Hertz: Poisson ratio of the {} body must lie in (-1, 0.5), got {}", which, poisson));
}

double distance(const grid::Point& a, const grid::Point& b) {
  return std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]));
}

// Largest edge of the boundary facets with an active node. Facets rather
// than cells: the active set lives on the surface, and graded meshes are much
// finer there than inside.
double active_zone_mesh_size(const grid::Mesh& mesh, const std::vector<int>& contact_nodes,
                             const std::vector<char>& active) {
  std::vector<char> node_active(mesh.n_nodes(), 0);
  for (std::size_t i = 0; i < contact_nodes.size(); ++i)
    if (active[i]) node_active[contact_nodes[i]] = 1;
  const int npf = grid::nodes_per_facet(grid::facet_type(mesh.cell_type));
  double h = 0.0;
  for (int f = 0; f < mesh.n_facets(); ++f) {
    bool touches = false;
    for (int k = 0; k < npf; ++k) touches = touches || node_active[mesh.facet_node(f, k)];
    if (!touches) continue;
    for (int k = 0; k < npf; ++k)
      h = std::max(h, distance(mesh.nodes[mesh.facet_node(f, k)], mesh.nodes[mesh.facet_node(f, (k + 1) % npf)]));
  }
  return h;
}

}  // namespace

double effective_modulus(double young1, double poisson1, double young2, double poisson2) {
  check_material(young1, poisson1, "first");
  check_material(young2, poisson2, "second");
  auto compliance = [](double e, double nu) { return std::isinf(e) ? 0.0 : (1.0 - nu * nu) / e; };
  return 1.0 / (compliance(young1, poisson1) + compliance(young2, poisson2));
}

double effective_radius(double radius1, double radius2) {
  if (!(radius1 > 0.0) || !(radius2 > 0.0))
    throw std::invalid_argument(
        fmt::format("Hertz: radii of curvature must be positive, got {} and {}", radius1, radius2));
  return 1.0 / (1.0 / radius1 + 1.0 / radius2);
}

HertzSolution hertz_solution(int dim, double force, double radius, double e_star) {
  constexpr double pi = std::numbers::pi;
  if (dim != 2 && dim != 3) throw std::invalid_argument(fmt::format("Hertz: dimension must be 2 or 3, got {}", dim));
  if (!(force >= 0.0)) throw std::invalid_argument(fmt::format("Hertz: contact force must be >= 0, got {}", force));
  if (!(radius > 0.0)) throw std::invalid_argument(fmt::format("Hertz: radius must be positive, got {}", radius));
  if (!(e_star > 0.0))
    throw std::invalid_argument(fmt::format("Hertz: effective modulus must be positive, got {}", e_star));
  if (force == 0.0) return {};
  if (dim == 2) {
    const double a = std::sqrt(4.0 * force * radius / (pi * e_star));
    return {a, 2.0 * force / (pi * a)};
  }
  const double a = std::cbrt(3.0 * force * radius / (4.0 * e_star));
  return {a, 3.0 * force / (2.0 * pi * a * a)};
}

HertzComparison compare_with_hertz(const ContactSummary& summary, const grid::Mesh& mesh,
                                   const std::vector<int>& contact_nodes, double radius, double e_star) {
  if (contact_nodes.size() != summary.active.size())
    throw std::invalid_argument(
        fmt::format("Hertz: {} contact nodes for a summary of {}", contact_nodes.size(), summary.active.size()));
  HertzComparison c;
  c.dim = mesh.dim;
  const auto& f = summary.total_force;
  const auto& n = summary.mean_normal;
  // The force on the body points against the constraint normal (into the
  // body); without a common normal (contact on opposite sides) fall back to
  // the magnitude.
  const double fn = -(f[0] * n[0] + f[1] * n[1] + f[2] * n[2]);
  c.force = n == grid::Point{0, 0, 0} ? std::sqrt(f[0] * f[0] + f[1] * f[1] + f[2] * f[2]) : std::max(fn, 0.0);
  c.radius = radius;
  c.e_star = e_star;
  c.hertz = hertz_solution(mesh.dim, c.force, radius, e_star);
  c.max_pressure = summary.max_pressure;
  c.contact_radius = summary.contact_radius;
  c.mesh_size = active_zone_mesh_size(mesh, contact_nodes, summary.active);
  return c;
}

}  // namespace cmg::contact
