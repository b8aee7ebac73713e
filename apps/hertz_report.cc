#include "apps/hertz_report.hh"

#include <fmt/format.h>

#include <cmath>
#include <cstdio>

#include "contact/hertz.hh"

namespace cmg::apps {
namespace {

void print_block(const HertzInput& in, const contact::HertzComparison& c) {
  const bool two_d = c.dim == 2;
  const std::string radius = std::isinf(in.counter_radius) ? fmt::format("{:g}", in.radius)
                                                           : fmt::format("{:.6g} (1/R = 1/{:g} + 1/{:g})", c.radius,
                                                                         in.radius, in.counter_radius);
  const char* modulus = in.deformable_bodies == 2 ? "E/(2(1-nu^2))" : "E/(1-nu^2)";
  std::printf("Hertz comparison (%dD%s; Hertz 1882, Johnson \"Contact Mechanics\" 1985, ch. 4):\n", c.dim,
              two_d ? ", plane strain, per unit length" : "");
  std::printf("  R = %s, E* = %s = %.6g (E = %g, nu = %g)\n", radius.c_str(), modulus, c.e_star, in.young, in.poisson);
  std::printf("  contact force F (normal)   %12.6e\n", c.force);
  std::printf("  Hertz a                    %12.6f   = %s\n", c.hertz.a,
              two_d ? "sqrt(4FR/(pi E*)), the half-width" : "(3FR/(4E*))^(1/3)");
  std::printf("  Hertz p0                   %12.6f   = %s\n", c.hertz.p0, two_d ? "2F/(pi a)" : "3F/(2 pi a^2)");
  std::printf("  measured p_max             %12.6f   p_max/p0  = %.4f\n", c.max_pressure, c.pressure_ratio());
  std::printf("  measured contact %-10s%12.6f   %s/a  = %.4f   (contact-zone mesh size %.4g = %.3f a)\n",
              two_d ? "half-width" : "radius", c.contact_radius, two_d ? "width" : "radius", c.radius_ratio(),
              c.mesh_size, c.hertz.a > 0 ? c.mesh_size / c.hertz.a : 0.0);
  if (c.force == 0.0) std::printf("  (no active contact node: nothing to compare)\n");
}

}  // namespace

Json hertz_report(const HertzInput& in, const grid::Mesh& mesh, const ConstrainedLevel& level, bool quiet) {
  const double e_star = in.deformable_bodies == 2
                            ? contact::effective_modulus(in.young, in.poisson, in.young, in.poisson)
                            : contact::effective_modulus(in.young, in.poisson);
  const contact::HertzComparison c =
      contact::compare_with_hertz(*level.solution.contact, mesh, level.solution.contact_nodes,
                                  contact::effective_radius(in.radius, in.counter_radius), e_star);
  if (!quiet) print_block(in, c);
  Json j = Json::object();
  j["force"] = c.force;
  j["radius"] = c.radius;
  j["e_star"] = c.e_star;
  j["a"] = c.hertz.a;
  j["p0"] = c.hertz.p0;
  j["max_pressure"] = c.max_pressure;
  j["pressure_ratio"] = c.pressure_ratio();
  j["contact_radius"] = c.contact_radius;
  j["radius_ratio"] = c.radius_ratio();
  j["mesh_size"] = c.mesh_size;
  return j;
}

const std::vector<std::string>& contact_output_fields() {
  static const std::vector<std::string> fields{"displacement", "contact_pressure", "contact_gap", "contact_active",
                                               "von_mises",    "stress",           "material_id"};
  return fields;
}

void print_paraview_hint(const std::string& directory, const std::string& name) {
  std::printf(
      "open %s/%s.xdmf in ParaView (fields: %s; Warp By Vector with displacement shows the "
      "deformation)\n",
      directory.c_str(), name.c_str(), fmt::format("{}", fmt::join(contact_output_fields(), ", ")).c_str());
}

}  // namespace cmg::apps
