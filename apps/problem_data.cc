#include "apps/problem_data.hh"

#include <fmt/format.h>

#include <set>

#include "apps/parameters.hh"

namespace cmg::apps {
namespace {

std::string names_of(const std::map<std::string, int>& names) {
  std::vector<std::string> v;
  for (const auto& [n, id] : names) v.push_back(n);
  return v.empty() ? std::string("none") : fmt::format("{}", fmt::join(v, ", "));
}

/// Materials by physical name; "default" covers every id not named.
void resolve_materials(const RunConfig& c, const grid::Mesh& mesh, const std::map<int, std::string>& forced,
                       ProblemData& p) {
  const MaterialInput* fallback = nullptr;
  std::map<int, const MaterialInput*> chosen;
  for (const auto& m : c.materials) {
    if (m.name == "default") {
      fallback = &m;
      continue;
    }
    bool for_body = false;
    for (const auto& b : c.bodies) for_body = for_body || b.material == m.name;
    auto it = mesh.material_names.find(m.name);
    if (it == mesh.material_names.end() && for_body) continue;
    if (it == mesh.material_names.end())
      throw InputError(fmt::format("{}: [materials.{}]: the mesh '{}' has no volume named '{}' (it has: {})", c.file,
                                   m.name, c.mesh_file, m.name, names_of(mesh.material_names)));
    chosen[it->second] = &m;
  }
  for (const auto& [id, name] : forced)
    for (const auto& m : c.materials)
      if (m.name == name) chosen[id] = &m;
  const std::set<int> ids(mesh.cell_material.begin(), mesh.cell_material.end());
  for (int id : ids) {
    const MaterialInput* m = chosen.count(id) ? chosen[id] : fallback;
    if (!m)
      throw InputError(
          fmt::format("{}: [materials]: no material for the cells with material id {} of '{}' "
                      "(name them, or give [materials.default])",
                      c.file, id, c.mesh_file));
    if (p.elastic) {
      const contact::LinearElasticMaterial mat{m->young, m->poisson};
      const contact::HyperelasticMaterial model = contact::make_material(m->model, m->young, m->poisson);
      try {
        mat.validate(m->name);
        std::visit([&](const auto& x) { x.validate(m->name); }, model);  // (neo-Hooke: also nu >= 0)
      } catch (const std::exception& e) {
        throw InputError(fmt::format("{}: [materials.{}]: {}", c.file, m->name, e.what()));
      }
      p.elastic_materials[id] = mat;
      p.hyperelastic_materials[id] = model;
      p.large_deformation = p.large_deformation || m->model != "linear";
    } else {
      p.conductivity[id] = m->conductivity;
    }
  }
}

contact::BoundaryCondition resolve_boundary(const RunConfig& c, const grid::Mesh& mesh, const BoundaryInput& b,
                                            int block_size) {
  if (!mesh.boundary_names.count(b.name))
    throw InputError(fmt::format("{}: [{}]: the mesh '{}' has no boundary named '{}' (it has: {})", c.file, b.where,
                                 c.mesh_file, b.name, names_of(mesh.boundary_names)));
  contact::BoundaryCondition bc;
  bc.boundary = b.name;
  bc.kind =
      b.type == "dirichlet" ? contact::BoundaryCondition::Kind::dirichlet : contact::BoundaryCondition::Kind::neumann;
  bc.motion = b.motion;
  for (std::size_t k = 0; k < b.components.size() && k < 3; ++k) {
    if (!b.components[k]) continue;
    if (static_cast<int>(k) >= block_size && bc.kind == contact::BoundaryCondition::Kind::dirichlet) {
      if (auto* d = std::get_if<double>(&*b.components[k]); d && *d == 0.0) continue;
      throw InputError(
          fmt::format("{}: [{}]: component {} given for a {}D problem", c.file, b.where, "xyz"[k], mesh.dim));
    }
    try {
      bc.value[k] = to_expression(*b.components[k]);
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: [{}]: {}", c.file, b.where, e.what()));
    }
  }
  return bc;
}

}  // namespace

ProblemData resolve_problem(const RunConfig& c, const grid::Mesh& mesh, const std::map<int, std::string>& forced) {
  ProblemData p;
  p.elastic = c.problem == "elasticity" || c.problem == "signorini";
  p.block_size = p.elastic ? mesh.dim : 1;
  // [verification]: one exact expression per solution component (fewer
  // would compare the missing ones with 0 in the L2 error and leave them out
  // of the nodal one), checked before anything is solved.
  const std::size_t d = static_cast<std::size_t>(p.block_size);
  if (!c.exact_solution.empty() && c.exact_solution.size() != d)
    throw InputError(fmt::format("{}: [verification]: exact needs {} entries (one per solution component), got {}",
                                 c.file, d, c.exact_solution.size()));
  if (!c.exact_gradient.empty() && c.exact_gradient.size() != d * mesh.dim)
    throw InputError(fmt::format("{}: [verification]: gradient needs {} entries (row-major du_i/dx_j), got {}", c.file,
                                 d * mesh.dim, c.exact_gradient.size()));
  if (!c.exact_gradient.empty() && c.exact_solution.empty())
    throw InputError(fmt::format("{}: [verification]: gradient needs exact as well", c.file));
  resolve_materials(c, mesh, forced, p);
  for (const auto& b : c.boundaries) p.conditions.push_back(resolve_boundary(c, mesh, b, p.block_size));
  try {
    for (std::size_t k = 0; k < c.body_force.size() && k < 3; ++k) p.body_force[k] = to_expression(c.body_force[k]);
    p.source = to_expression(c.source);
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: [load]: {}", c.file, e.what()));
  }
  return p;
}

}  // namespace cmg::apps
