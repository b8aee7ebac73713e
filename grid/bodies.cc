#include "grid/bodies.hh"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <set>
#include <stdexcept>

#include "grid/mesh_geometry.hh"

namespace cmg::grid {

namespace {

// Dispatches to the projector of the body an (offset) entity tag belongs to.
class MultiBodyProjector final : public BoundaryProjector {
 public:
  explicit MultiBodyProjector(std::vector<std::unique_ptr<BoundaryProjector>> parts) : parts_(std::move(parts)) {}

  void project(const GeometricEntity& e, std::vector<Point>& points) const override {
    const auto [body, local] = split(e);
    if (const BoundaryProjector* p = part(body)) p->project(local, points);
  }

  GeometricEntity common_boundary(const GeometricEntity& a, const GeometricEntity& b, const Point& p) const override {
    const auto [body_a, local_a] = split(a);
    const auto [body_b, local_b] = split(b);
    const BoundaryProjector* pr = part(body_a);
    if (body_a != body_b || !pr) return {-1, -1};  // bodies are disjoint: no common curve
    GeometricEntity c = pr->common_boundary(local_a, local_b, p);
    if (c.dim >= 0) c.tag += body_a * kBodyTagStride;
    return c;
  }

 private:
  static std::pair<int, GeometricEntity> split(const GeometricEntity& e) {
    if (e.dim < 0 || e.tag < 0) return {0, e};
    return {e.tag / kBodyTagStride, {e.dim, e.tag % kBodyTagStride}};
  }
  const BoundaryProjector* part(int body) const {
    return body >= 0 && body < int(parts_.size()) ? parts_[body].get() : nullptr;
  }

  std::vector<std::unique_ptr<BoundaryProjector>> parts_;
};

[[noreturn]] void fail(const std::string& what) { throw std::invalid_argument("merge_bodies: " + what); }

// Renumbers the ids of one kind (materials or boundaries) of all bodies and
// builds the merged names by the rule of bodies.hh. ids[b] are the ids in use
// in body b (named or not); new_id[b] maps them.
void merge_names(const std::vector<Body>& bodies, const std::vector<std::set<int>>& ids,
                 std::map<std::string, int> Mesh::*names, std::vector<std::map<int, int>>& new_id,
                 std::map<std::string, int>& merged) {
  new_id.assign(bodies.size(), {});
  int next = 1;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    std::set<int> all = ids[b];
    for (const auto& [n, id] : bodies[b].mesh.*names) all.insert(id);
    for (int id : all) new_id[b][id] = next++;
  }
  std::map<std::string, int> count;
  for (const Body& body : bodies)
    for (const auto& [n, id] : body.mesh.*names) ++count[n];
  for (std::size_t b = 0; b < bodies.size(); ++b)
    for (const auto& [n, id] : bodies[b].mesh.*names) {
      merged[bodies[b].name + "/" + n] = new_id[b][id];
      if (count[n] == 1) merged[n] = new_id[b][id];
    }
}

}  // namespace

LoadedMesh merge_bodies(std::vector<Body> bodies) {
  if (bodies.empty()) fail("no bodies");
  if (bodies.size() > std::size_t(std::numeric_limits<int>::max() / kBodyTagStride))
    fail("too many bodies (" + std::to_string(bodies.size()) + ")");
  std::set<std::string> seen;
  for (const Body& b : bodies) {
    if (b.name.empty()) fail("a body without a name (from '" + b.mesh.source + "')");
    if (b.name.find('/') != std::string::npos)
      fail("body name '" + b.name + "' contains '/', which separates body and physical names");
    if (!seen.insert(b.name).second) fail("two bodies named '" + b.name + "'");
  }
  const Mesh& first = bodies.front().mesh;
  for (const Body& b : bodies) {
    if (b.mesh.dim != first.dim || b.mesh.cell_type != first.cell_type)
      fail("all bodies need the same cell type: '" + first.source + "' (body '" + bodies.front().name + "') has " +
           name(first.cell_type) + ", '" + b.mesh.source + "' (body '" + b.name + "') has " + name(b.mesh.cell_type));
  }

  std::vector<std::set<int>> materials(bodies.size()), boundaries(bodies.size());
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    materials[b].insert(bodies[b].mesh.cell_material.begin(), bodies[b].mesh.cell_material.end());
    boundaries[b].insert(bodies[b].mesh.facet_tag.begin(), bodies[b].mesh.facet_tag.end());
  }
  LoadedMesh out;
  Mesh& m = out.mesh;
  m.dim = first.dim;
  m.cell_type = first.cell_type;
  std::vector<std::map<int, int>> material_id, boundary_id;
  merge_names(bodies, materials, &Mesh::material_names, material_id, m.material_names);
  merge_names(bodies, boundaries, &Mesh::boundary_names, boundary_id, m.boundary_names);

  // Entity information is kept only if every body has it: refinement needs
  // it for all facets or none.
  bool entities = true, tags = true;
  for (const Body& b : bodies) {
    entities = entities && b.mesh.facet_entity.size() == b.mesh.facet_tag.size();
    tags = tags && int(b.mesh.node_file_tag.size()) == b.mesh.n_nodes() &&
           int(b.mesh.cell_file_tag.size()) == b.mesh.n_cells() &&
           int(b.mesh.facet_file_tag.size()) == b.mesh.n_facets();
  }
  std::vector<std::unique_ptr<BoundaryProjector>> projectors;
  bool any_projector = false;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const Mesh& s = bodies[b].mesh;
    const int node0 = m.n_nodes();
    const int body = static_cast<int>(b);
    m.bodies.push_back({bodies[b].name, s.source});
    m.source += (b ? " + " : "") + s.source;
    m.nodes.insert(m.nodes.end(), s.nodes.begin(), s.nodes.end());
    m.node_body.insert(m.node_body.end(), s.nodes.size(), body);
    for (int v : s.cells) m.cells.push_back(v + node0);
    for (int id : s.cell_material) m.cell_material.push_back(material_id[b].at(id));
    m.cell_body.insert(m.cell_body.end(), s.cell_material.size(), body);
    for (int v : s.facets) m.facets.push_back(v + node0);
    for (int t : s.facet_tag) m.facet_tag.push_back(boundary_id[b].at(t));
    if (entities)
      for (GeometricEntity e : s.facet_entity) {
        if (e.dim >= 0) {
          if (e.tag < 0 || e.tag >= kBodyTagStride)
            fail("'" + s.source + "': entity tag " + std::to_string(e.tag) + " too large for the body offset");
          e.tag += body * kBodyTagStride;
        }
        m.facet_entity.push_back(e);
      }
    if (tags) {  // the file tags of each body (so tags of different bodies may repeat)
      m.node_file_tag.insert(m.node_file_tag.end(), s.node_file_tag.begin(), s.node_file_tag.end());
      m.cell_file_tag.insert(m.cell_file_tag.end(), s.cell_file_tag.begin(), s.cell_file_tag.end());
      m.facet_file_tag.insert(m.facet_file_tag.end(), s.facet_file_tag.begin(), s.facet_file_tag.end());
    }
    any_projector = any_projector || bodies[b].projector;
    projectors.push_back(std::move(bodies[b].projector));
  }
  if (any_projector) out.projector = std::make_unique<MultiBodyProjector>(std::move(projectors));
  return out;
}

void label_connected_bodies(Mesh& mesh) {
  const std::vector<int> node_component = node_components(mesh);
  const int npc = nodes_per_cell(mesh.cell_type);
  // Components numbered by their first cell.
  std::map<int, int> component;
  std::vector<int> cell_body(mesh.n_cells());
  for (int c = 0; c < mesh.n_cells(); ++c) {
    const int r = node_component[mesh.cell_node(c, 0)];
    auto it = component.emplace(r, int(component.size())).first;
    cell_body[c] = it->second;
  }
  const int n = static_cast<int>(component.size());
  if (n < 2) return;
  std::vector<std::set<int>> ids(n);
  for (int c = 0; c < mesh.n_cells(); ++c) ids[cell_body[c]].insert(mesh.cell_material[c]);
  std::set<std::string> taken;
  mesh.bodies.assign(n, {});
  for (int b = 0; b < n; ++b) {
    std::string name;
    if (ids[b].size() == 1)
      for (const auto& [nm, id] : mesh.material_names)
        if (id == *ids[b].begin() && nm.find('/') == std::string::npos) name = nm;
    if (name.empty() || taken.count(name)) name = "part" + std::to_string(b);
    taken.insert(name);
    mesh.bodies[b] = {name, mesh.source};
  }
  mesh.cell_body = std::move(cell_body);
  mesh.node_body.assign(mesh.n_nodes(), 0);
  for (int c = 0; c < mesh.n_cells(); ++c)
    for (int k = 0; k < npc; ++k) mesh.node_body[mesh.cell_node(c, k)] = mesh.cell_body[c];
}

NameMatch find_name(const std::map<std::string, int>& names, const std::string& name) {
  NameMatch m;
  if (auto it = names.find(name); it != names.end()) {
    m.id = it->second;
    return m;
  }
  if (name.find('/') != std::string::npos) return m;
  const std::string suffix = "/" + name;
  for (const auto& [n, id] : names)
    if (n.size() > suffix.size() && n.compare(n.size() - suffix.size(), suffix.size(), suffix) == 0)
      m.candidates.push_back(n);
  return m;
}

BodyPart body_part(const Mesh& mesh, int body) {
  BodyPart p;
  if (mesh.cell_body.empty()) {
    p.nodes.resize(mesh.n_nodes());
    p.cells.resize(mesh.n_cells());
    std::iota(p.nodes.begin(), p.nodes.end(), 0);
    std::iota(p.cells.begin(), p.cells.end(), 0);
    return p;
  }
  for (int c = 0; c < mesh.n_cells(); ++c)
    if (mesh.cell_body[c] == body) p.cells.push_back(c);
  for (int v = 0; v < mesh.n_nodes(); ++v)
    if (mesh.node_body[v] == body) p.nodes.push_back(v);
  return p;
}

}  // namespace cmg::grid
