#include "apps/mesh_input.hh"

#include <fmt/format.h>

#include <map>
#include <set>
#include <utility>
#include <vector>

#include "apps/parameters.hh"
#include "grid/bodies.hh"
#include "grid/mesh_geometry.hh"

namespace cmg::apps {

namespace {

std::string too_large_hint(const RunConfig& c) {
  return fmt::format(
      " by the memory limit (--max-memory) once refined mesh.levels = {} times; use a larger mesh "
      "size or fewer levels",
      c.levels);
}

// Coincident nodes of two pieces (connected components) of one physical
// volume: the volume is split by duplicate nodes along a whole cut (meshed as
// two pieces), which silently changes the answer, unless the problem couples
// the two sides there by a [[contact.pair]] (a mortar interface, glued or in
// contact, has matching points on both sides). Distinct physical volumes
// may touch anywhere: they are distinct bodies. Copies inside one body are refused earlier
// (grid::validate_mesh). Pair names the mesh does not have are reported
// later, where they are used: then nothing is checked here.
void check_touching_bodies(const RunConfig& c, const grid::Mesh& mesh) {
  if (mesh.node_body.empty()) return;
  const auto coincident = grid::find_coincident_nodes(mesh, grid::coincidence_tolerance(mesh));
  if (coincident.empty()) return;
  std::vector<std::pair<int, int>> coupled;  // boundary tags of the two sides of each pair
  for (const PairInput& p : c.contact.pairs) {
    const int s = grid::find_name(mesh.boundary_names, p.slave).id,
              m = grid::find_name(mesh.boundary_names, p.master).id;
    if (s < 0 || m < 0) return;
    coupled.push_back({s, m});
  }
  std::vector<std::set<int>> volumes(mesh.bodies.size());  // material ids of each body
  for (int k = 0; k < mesh.n_cells(); ++k) volumes[mesh.cell_body[k]].insert(mesh.cell_material[k]);
  auto share_a_volume = [&](int a, int b) {
    for (int id : volumes[a])
      if (volumes[b].count(id)) return true;
    return false;
  };
  std::map<int, std::set<int>> tags;  // boundary tags at the coincident nodes
  for (auto [a, b] : coincident) tags[a], tags[b];
  for (int f = 0; f < mesh.n_facets(); ++f)
    for (int k = 0; k < grid::nodes_per_facet(grid::facet_type(mesh.cell_type)); ++k)
      if (auto it = tags.find(mesh.facet_node(f, k)); it != tags.end()) it->second.insert(mesh.facet_tag[f]);
  for (auto [a, b] : coincident) {
    const int ba = mesh.node_body[a], bb = mesh.node_body[b];
    if (ba == bb || !share_a_volume(ba, bb)) continue;
    bool ok = false;
    for (auto [s, m] : coupled)
      ok = ok || (tags[a].count(s) && tags[b].count(m)) || (tags[a].count(m) && tags[b].count(s));
    if (ok) continue;
    const grid::Point& x = mesh.nodes[a];
    throw InputError(fmt::format(
        "{}: [mesh]: '{}': {} and {} coincide at ({}, {}, {}) but belong to two pieces ('{}' and '{}') of one "
        "physical volume that no [[contact.pair]] couples there: the volume is cut open between them; if it is one "
        "body, merge the duplicate nodes (gmsh: Coherence), else couple the two sides by a [[contact.pair]]",
        c.file, mesh.source, grid::node_label(mesh, a), grid::node_label(mesh, b), x[0], x[1], x[2],
        mesh.bodies[ba].name, mesh.bodies[bb].name));
  }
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
    check_touching_bodies(c, loaded.mesh);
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
