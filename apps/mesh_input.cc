#include "apps/mesh_input.hh"

#include <fmt/format.h>

#include "apps/parameters.hh"
#include "grid/bodies.hh"

namespace cmg::apps {

namespace {

std::string too_large_hint(const RunConfig& c) {
  return fmt::format(
      " by the memory limit (--max-memory) once refined mesh.levels = {} times; use a larger mesh "
      "size or fewer levels",
      c.levels);
}

}  // namespace

grid::LoadedMesh load_run_mesh(const RunConfig& c, std::function<long(int dim)> max_cells) {
  if (c.bodies.empty()) {
    grid::LoadedMesh loaded;
    try {
      grid::MeshReadOptions mro;
      mro.mesh_size = c.mesh_size;
      mro.parameters = c.geo_parameters;
      mro.max_cells = max_cells;
      loaded = grid::load_mesh(c.mesh_file, mro);
    } catch (const grid::MeshTooLargeError& e) {
      throw InputError(fmt::format("{}: [mesh]: {}{}", c.file, e.what(), too_large_hint(c)));
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: [mesh]: {}", c.file, e.what()));
    }
    grid::label_connected_bodies(loaded.mesh);
    return loaded;
  }
  std::vector<grid::Body> bodies;
  for (const BodyInput& b : c.bodies) {
    try {
      grid::MeshReadOptions mro;
      mro.mesh_size = b.mesh_size;
      mro.parameters = b.parameters;
      mro.max_cells = max_cells;
      grid::LoadedMesh m = grid::load_mesh(b.file, mro);
      bodies.push_back({b.name, std::move(m.mesh), std::move(m.projector)});
    } catch (const grid::MeshTooLargeError& e) {
      throw InputError(fmt::format("{}: [{}] (body '{}'): {}{}", c.file, b.where, b.name, e.what(), too_large_hint(c)));
    } catch (const std::exception& e) {
      throw InputError(fmt::format("{}: [{}] (body '{}'): {}", c.file, b.where, b.name, e.what()));
    }
  }
  try {
    return grid::merge_bodies(std::move(bodies));
  } catch (const std::exception& e) {
    throw InputError(fmt::format("{}: [body]: {}", c.file, e.what()));
  }
}

void check_ambiguous_names(const RunConfig& c, const grid::Mesh& mesh) {
  auto check = [&](const std::map<std::string, int>& names, const std::string& name, const std::string& where,
                   const char* kind) {
    const grid::NameMatch m = grid::find_name(names, name);
    if (m.ambiguous())
      throw InputError(fmt::format("{}: [{}]: the {} name '{}' is ambiguous: several bodies have it; write one of {}",
                                   c.file, where, kind, name, fmt::join(m.candidates, ", ")));
  };
  for (const auto& m : c.materials)
    if (m.name != "default") check(mesh.material_names, m.name, "materials." + m.name, "volume");
  for (const auto& b : c.boundaries) check(mesh.boundary_names, b.name, b.where, "boundary");
  for (const auto& p : c.contact.pairs) {
    check(mesh.boundary_names, p.slave, p.where, "boundary");
    check(mesh.boundary_names, p.master, p.where, "boundary");
  }
  for (const auto& n : c.contact.boundaries) check(mesh.boundary_names, n, "contact", "boundary");
}

std::map<int, std::string> body_materials(const RunConfig& c, const grid::Mesh& mesh) {
  std::map<int, std::string> out;
  if (c.bodies.empty() || mesh.cell_body.empty()) return out;
  for (int k = 0; k < mesh.n_cells(); ++k) {
    const std::string& m = c.bodies[mesh.cell_body[k]].material;
    if (!m.empty()) out[mesh.cell_material[k]] = m;
  }
  return out;
}

}  // namespace cmg::apps
