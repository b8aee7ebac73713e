// Solutions per level in a small binary file, so that separate runs (one
// process per solver in `contactmg compare`, each with its own peak memory)
// can be measured against the same reference solution.
// Format: "CMGSOL2\0", count, then per level: level (int64), size (int64),
// the mesh fingerprint (uint64, 0: not recorded), size doubles. Global
// coordinates, node-major dofs.
//
// The fingerprint (mesh_fingerprint: a hash of the level's node
// coordinates in their order) lets a reader refuse a solution of another
// mesh or another node numbering (mesh.node_ordering, mesh.size, ...) of
// the same size, which would otherwise be compared dof by dof with the
// wrong nodes.
#pragma once

#include <cstdint>
#include <map>
#include <string>

#include "grid/mesh.hh"
#include "solver/types.hh"

namespace cmg::apps {

/// FNV-1a over the bytes of the node coordinates, never 0.
std::uint64_t mesh_fingerprint(const grid::Mesh& mesh);

/// `meshes`: the fingerprint per level (a level without one records 0).
void write_solutions(const std::string& file, const std::map<int, solver::Vector>& solutions,
                     const std::map<int, std::uint64_t>& meshes = {});
/// Throws InputError naming the file if it is missing or malformed (a file
/// of the format before the fingerprints included). The fingerprints go to
/// `meshes` if given.
std::map<int, solver::Vector> read_solutions(const std::string& file, std::map<int, std::uint64_t>* meshes = nullptr);

}  // namespace cmg::apps
