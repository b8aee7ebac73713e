// The mesh of a `contactmg run`: [mesh] file (one gmsh file, possibly with
// several volumes) or [[body]] entries (one file per body, merged by
// grid::merge_bodies), and the checks of the physical names the parameter
// file uses against it (the naming rule of grid/bodies.hh).
#pragma once

#include <map>
#include <string>

#include "apps/run_config.hh"
#include "grid/gmsh_reader.hh"

namespace cmg::apps {

/// Loads the mesh(es); a single file with several connected components is
/// labelled by grid::label_connected_bodies (for per-body output). Throws
/// InputError naming the parameter file, the [[body]] entry and the mesh
/// file (missing file, gmsh errors, different cell types, invalid meshes),
/// and for coincident nodes (distinct node tags at one point) of two pieces
/// of one physical volume that no [[contact.pair]] couples there (a slit).
/// `max_cells` set: a .geo meshed with mesh.size is refused before meshing
/// if its cell count would exceed it (grid::MeshReadOptions::max_cells).
grid::LoadedMesh load_run_mesh(const RunConfig& c, std::function<long(int dim)> max_cells = {});

/// Throws InputError (file, entry, candidates) for a physical name of the
/// parameter file that several bodies have, written without "body/".
/// Unknown names are reported later, where they are used.
void check_ambiguous_names(const RunConfig& c, const grid::Mesh& mesh);

/// [[body]] material = "NAME": material id -> NAME for the cells of such bodies.
std::map<int, std::string> body_materials(const RunConfig& c, const grid::Mesh& mesh);

}  // namespace cmg::apps
