// Several bodies in one Mesh: meshes read from separate files (or one file
// used twice with different parameters) merged into one disjoint mesh, so
// that assembly, mortar pairs (two surfaces of the same mesh object) and the
// hierarchy work unchanged -- refining the merged mesh refines every body in
// its own right, because no cell, facet or edge joins two bodies.
//
// Naming rule (the same for volumes and boundaries): every physical name n of
// body b is available qualified as "b/n"; it is also available unqualified as
// "n" if no other body has a physical name n of the same kind. So the same
// .geo may be used for two bodies: its names are then written qualified.
// find_name tells an unknown name from an ambiguous one (candidates).
//
// Ids are renumbered: material ids and boundary tags become 1, 2, ... in the
// order (body, original id), so different bodies never share an id (an
// unnamed id of one body must not pick up another body's name).
//
// Projection: gmsh entity tags of different models collide, so the merged
// mesh stores the entity tag of body b as b * kBodyTagStride + tag (body 0
// keeps its tags); the merged projector (MultiBodyProjector) splits the tag
// again and asks the body's own projector.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "grid/gmsh_reader.hh"
#include "grid/mesh.hh"

namespace cmg::grid {

/// Entity tags of body b are offset by b * kBodyTagStride in a merged mesh.
inline constexpr int kBodyTagStride = 1 << 24;

/// One body to merge; the projector may be null (then its new boundary
/// nodes are not projected).
struct Body {
  std::string name;  ///< non-empty, unique, no '/'
  Mesh mesh;
  std::unique_ptr<BoundaryProjector> projector;
};

/// The disjoint union of the bodies, in order (body 0's nodes first, ...).
/// The result's projector owns the bodies' projectors (null if all are
/// null). Throws std::invalid_argument for: no bodies, empty, duplicate
/// names or names with '/', different dimensions or cell types (naming both
/// sources), an entity tag >= kBodyTagStride, or too many bodies for the
/// tag offset.
LoadedMesh merge_bodies(std::vector<Body> bodies);

/// The bodies of a mesh read from one file: its connected components (cells
/// joined through shared nodes). With two or more components sets
/// mesh.bodies / node_body / cell_body (names: the volume name if the
/// component has cells of one named volume only and that name is not taken
/// yet, else "part<k>"; source: mesh.source); with one component changes
/// nothing. Names and ids are not changed.
void label_connected_bodies(Mesh& mesh);

/// Result of looking up a physical name under the naming rule above.
struct NameMatch {
  int id = -1;                          ///< the id/tag, -1 if not found
  std::vector<std::string> candidates;  ///< id < 0: qualified names "b/name" that exist
  bool ambiguous() const { return id < 0 && candidates.size() > 1; }
};
NameMatch find_name(const std::map<std::string, int>& names, const std::string& name);

/// The nodes and cells of one body (indices into the mesh), ascending; all
/// of them for body 0 of a mesh without bodies.
struct BodyPart {
  std::vector<int> nodes, cells;
};
BodyPart body_part(const Mesh& mesh, int body);

}  // namespace cmg::grid
