#include "apps/run_output.hh"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <limits>

#include "apps/parameters.hh"
#include "contact/error_norms.hh"
#include "contact/hyperelastic_energy.hh"
#include "contact/postprocess.hh"

namespace cmg::apps {

double max_propagating_nan(double a, double b) { return std::isnan(a) || std::isnan(b) ? NAN : std::max(a, b); }

namespace {

std::vector<contact::Expression> expressions(const RunConfig& cfg, const std::vector<ScalarInput>& in) {
  std::vector<contact::Expression> out;
  try {
    for (const auto& e : in) out.push_back(to_expression(e));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: [verification]: {}", cfg.file, e.what()));
  }
  return out;
}

/// Verification against an exact solution: max nodal error relative to the
/// max exact value, L2 and energy errors; for elasticity also the spread of
/// the cell stresses (0 for a constant stress state: the patch test).
Json verification(const RunConfig& cfg, const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& x) {
  const int d = data.block_size, dim = mesh.dim;
  const std::vector<contact::Expression> ex = expressions(cfg, cfg.exact_solution);
  Json vj = Json::object();
  auto exact_value = [&](const grid::Point& p) {
    std::array<double, 3> v{0, 0, 0};
    for (std::size_t k = 0; k < ex.size() && k < 3; ++k) v[k] = ex[k](p[0], p[1], p[2]);
    return v;
  };
  vj["l2_error"] = contact::l2_error(mesh, x, d, exact_value);
  if (!cfg.exact_gradient.empty()) {
    const std::vector<contact::Expression> gx = expressions(cfg, cfg.exact_gradient);
    auto exact_grad = [&](const grid::Point& p) {
      std::array<double, 9> g{};
      for (int i = 0; i < d; ++i)
        for (int j = 0; j < dim; ++j) g[3 * i + j] = gx[i * dim + j](p[0], p[1], p[2]);
      return g;
    };
    // (Large deformation: the H1 seminorm; the linear energy norm would not be the model's.)
    vj["energy_error"] = data.elastic && !data.large_deformation
                             ? contact::energy_error(mesh, data.elastic_materials, x, exact_grad)
                             : contact::h1_seminorm_error(mesh, x, d, exact_grad);
  }
  const contact::NodalError nodal = contact::nodal_error(mesh, x, d, exact_value, static_cast<int>(ex.size()));
  vj["max_nodal_error"] = nodal.max_error;
  vj["relative_nodal_error"] = nodal.relative();
  if (data.elastic && !data.large_deformation)
    vj["relative_stress_spread"] = contact::relative_stress_spread(mesh, data.elastic_materials, x);
  return vj;
}

// A cell stress field `name` and its von Mises field; the largest von Mises value into the result.
void add_stress_field_pair(const char* name, const std::vector<contact::Stress>& stress, std::vector<Field>& fields,
                           Json& result) {
  const std::size_t n = stress.size();
  Field s{Field::Center::cell, name, 6, {}};
  s.values.resize(n * 6);
  Field vm{Field::Center::cell, "von_mises", 1, {}};
  vm.values.resize(n);
  double vm_max = 0;
  for (std::size_t c = 0; c < n; ++c) {
    for (int k = 0; k < 6; ++k) s.values[c * 6 + k] = stress[c][k];
    vm.values[c] = contact::von_mises(stress[c]);
    vm_max = max_propagating_nan(vm_max, vm.values[c]);
  }
  result["max_von_mises"] = vm_max;
  fields.push_back(std::move(s));
  fields.push_back(std::move(vm));
}

void add_stress_fields(const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& x,
                       std::vector<Field>& fields, Json& result) {
  add_stress_field_pair("stress", contact::cell_stress(mesh, data.elastic_materials, x), fields, result);
}

// Large deformation: the Cauchy (true) stress on the reference cells.
void add_cauchy_stress_fields(const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& x,
                              std::vector<Field>& fields, Json& result) {
  add_stress_field_pair("cauchy_stress", contact::cauchy_stress(mesh, data.hyperelastic_materials, x), fields, result);
}

void add_constraint_fields(const grid::Mesh& mesh, const contact::Solution& sol, std::vector<Field>& fields) {
  if (!sol.contact) {
    // Per node: some dof at a bound (sol.active is per dof).
    Field act{Field::Center::node, "active", 1, std::vector<double>(mesh.n_nodes(), 0.0)};
    const std::size_t d = sol.active.size() / std::max<std::size_t>(1, mesh.nodes.size());
    for (std::size_t i = 0; i < sol.active.size(); ++i)
      if (sol.active[i]) act.values[i / d] = 1.0;
    fields.push_back(std::move(act));
    return;
  }
  add_contact_fields(mesh, sol.contact_nodes, *sol.contact, fields);
}

}  // namespace

void add_contact_fields(const grid::Mesh& mesh, const std::vector<int>& nodes, const contact::ContactSummary& cs,
                        std::vector<Field>& fields) {
  Field pr{Field::Center::node, "contact_pressure", 1, std::vector<double>(mesh.n_nodes(), 0.0)};
  Field gap{Field::Center::node, "contact_gap", 1, std::vector<double>(mesh.n_nodes(), 0.0)};
  Field act{Field::Center::node, "contact_active", 1, std::vector<double>(mesh.n_nodes(), 0.0)};
  for (std::size_t i = 0; i < nodes.size(); ++i) {
    const int p = nodes[i];
    pr.values[p] = cs.pressure[i];
    gap.values[p] = cs.gap[i];
    act.values[p] = cs.active[i];
  }
  fields.push_back(std::move(pr));
  fields.push_back(std::move(gap));
  fields.push_back(std::move(act));
}

std::vector<Field> large_deformation_fields(const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& u,
                                            const contact::ContactState* contact, Json& result) {
  std::vector<Field> fields = displacement_field(data, mesh, u);
  if (u.allFinite()) add_cauchy_stress_fields(data, mesh, u, fields, result);
  if (contact && !contact->nodes.empty()) add_contact_fields(mesh, contact->nodes, contact->summary, fields);
  Field mat{Field::Center::cell, "material_id", 1, {}};
  mat.values.assign(mesh.cell_material.begin(), mesh.cell_material.end());
  fields.push_back(std::move(mat));
  return fields;
}

Json result_summary(const RunConfig& cfg, const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& x,
                    double energy) {
  const int d = data.block_size;
  Json result = Json::object();
  result["energy"] = energy;
  if (data.elastic) {
    double umax = 0;  // hypot: no overflow (or underflow to 0) of the squares
    for (int i = 0; i < mesh.n_nodes(); ++i)
      umax = max_propagating_nan(umax, std::hypot(x[i * d], d > 1 ? x[i * d + 1] : 0.0, d > 2 ? x[i * d + 2] : 0.0));
    result["max_displacement"] = umax;
  } else {
    result["max_solution"] = x.size() ? x.maxCoeff<Eigen::PropagateNaN>() : 0.0;
    result["min_solution"] = x.size() ? x.minCoeff<Eigen::PropagateNaN>() : 0.0;
  }
  if (!cfg.exact_solution.empty()) {
    const auto t0 = std::chrono::steady_clock::now();
    result["verification"] = verification(cfg, data, mesh, x);
    // Post-processing the parameter file asked for, not part of the solve:
    // its time is reported on its own (muParser at every quadrature point).
    result["verification"]["seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  }
  return result;
}

void add_contact_summary(const ConstrainedLevel& c, Json& result) {
  result["active_dofs"] = c.solution.n_active;
  if (c.solution.contact) add_contact_figures(*c.solution.contact, c.solution.u.allFinite(), result);
}

void add_contact_figures(const contact::ContactSummary& cs, bool finite_state, Json& result) {
  // A NaN gap makes a node inactive with pressure 0 in the library's
  // figures: a non-finite solution has no contact figures (null), never 0.
  bool finite = finite_state;
  for (std::size_t i = 0; i < cs.gap.size(); ++i) finite = finite && std::isfinite(cs.gap[i]);
  for (std::size_t i = 0; i < cs.pressure.size(); ++i) finite = finite && std::isfinite(cs.pressure[i]);
  const double unknown = std::numeric_limits<double>::quiet_NaN();
  Json& cj = result["contact"];
  cj["contact_nodes"] = cs.n_contact_nodes;
  cj["active_nodes"] = finite ? Json(cs.n_active) : Json();
  cj["max_pressure"] = finite ? cs.max_pressure : unknown;
  cj["contact_radius"] = finite ? cs.contact_radius : unknown;
  cj["contact_area"] = finite ? cs.contact_area : unknown;
  cj["total_force"] = finite ? Json(std::vector<double>{cs.total_force[0], cs.total_force[1], cs.total_force[2]})
                             : Json(std::vector<double>{unknown, unknown, unknown});
}

std::vector<Field> displacement_field(const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& x) {
  const int d = data.block_size;
  Field u{Field::Center::node, data.elastic ? "displacement" : "solution", data.elastic ? 3 : 1, {}};
  u.values.assign(static_cast<std::size_t>(mesh.n_nodes()) * u.components, 0.0);
  for (int i = 0; i < mesh.n_nodes(); ++i)
    for (int k = 0; k < d; ++k) u.values[i * u.components + k] = x[i * d + k];
  return {std::move(u)};
}

std::vector<Field> solution_fields(const ProblemData& data, const grid::Mesh& mesh, const solver::Vector& x,
                                   const ConstrainedLevel* constrained, Json& result) {
  // Large deformation: the Cauchy stress (the small-strain one would be wrong).
  if (data.large_deformation) return large_deformation_fields(data, mesh, x, nullptr, result);
  std::vector<Field> fields = displacement_field(data, mesh, x);
  if (data.elastic) add_stress_fields(data, mesh, x, fields, result);
  if (constrained) add_constraint_fields(mesh, constrained->solution, fields);
  Field mat{Field::Center::cell, "material_id", 1, {}};
  mat.values.assign(mesh.cell_material.begin(), mesh.cell_material.end());
  fields.push_back(std::move(mat));
  return fields;
}

}  // namespace cmg::apps
