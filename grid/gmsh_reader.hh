// Reading meshes through the gmsh C++ API (gmsh 4.8): .geo (and other CAD
// files gmsh opens) are meshed on the fly, .msh (format 4) files are read.
// Physical groups become material ids (top dimension) and boundary tags
// (dimension - 1); the CAD model stays loaded so that nodes created by
// refinement can be projected back onto curved boundaries (BoundaryProjector).
//
// What is read (see load_mesh): one cell type per mesh (tri3, quad4, tet4,
// hex8); cells of the top-dimensional physical groups (all cells, material 0,
// if there are none); facets of the (dim-1)-dimensional physical groups,
// with the gmsh entity they lie on; nodes renumbered 0..n-1 in increasing gmsh
// tag order, only those used by cells, their gmsh tags kept for messages
// (Mesh::node_file_tag, cell_file_tag, facet_file_tag). After reading, 2D meshes that are
// clockwise throughout are flipped, the mesh is validated (validate_mesh),
// and the facets are oriented outward (orient_facets_outward).
//
// Threading and gmsh state: gmsh is initialised once per process and is not
// thread-safe; every gmsh call in this library is serialised by one mutex.
// gmsh options are global: options set by a .geo file (Mesh.Algorithm, ...)
// persist into later loads, except those load_mesh sets itself.
#pragma once

#include <array>
#include <functional>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "grid/mesh.hh"
#include "grid/mesh_geometry.hh"  // validate_mesh, called by load_mesh

namespace cmg::grid {

struct MeshReadOptions {
  /// > 0: Mesh.MeshSizeMax = mesh_size and Mesh.MeshSizeMin = 0 when meshing a
  /// .geo (ignored for .msh, and by transfinite meshes).
  double mesh_size = 0.0;
  /// 0: gmsh prints nothing (errors are still collected for the exception);
  /// > 0: gmsh prints to the terminal with General.Verbosity = verbosity.
  int verbosity = 0;
  /// ONELAB numbers set before parsing: they override the defaults of a
  /// .geo's DefineConstant[...] (e.g. {"N", 2} for data/cube.geo).
  std::map<std::string, double> parameters = {};
  /// Set (with mesh_size > 0): before meshing a .geo, estimate its cell count
  /// from the domain's measure and mesh_size (a lower bound: mesh_size is the
  /// largest cell size) and refuse with the estimate if it exceeds
  /// max_cells(dim) (a resource guard: a mistyped size must not run the
  /// machine out of memory).
  std::function<long(int dim)> max_cells = {};
};

/// A .geo whose mesh would exceed MeshReadOptions::max_cells (not meshed).
class MeshTooLargeError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Moves points onto the CAD entities boundary facets lie on.
/// Not thread-safe to call concurrently with other gmsh use (serialised).
class BoundaryProjector {
 public:
  virtual ~BoundaryProjector() = default;
  /// Move points onto the geometric entity (dim 1 curve or dim 2 surface):
  /// orthogonal projection, in place, one batch. The gmsh projector leaves
  /// points on straight curves and planar surfaces where they are (midpoint
  /// refinement already puts them there exactly; the built-in kernel's
  /// closest point is only ~1e-10 accurate), and on curved entities keeps a
  /// projected point only if it is closer to the entity than the original.
  virtual void project(const GeometricEntity& e, std::vector<Point>& points) const = 0;
  /// The curve shared by two surfaces (dim-2 entities) closest to point p, or
  /// {-1,-1} if none. Needed for nodes created on edges between two boundary
  /// facets of different surfaces.
  virtual GeometricEntity common_boundary(const GeometricEntity& a, const GeometricEntity& b, const Point& p) const = 0;
};

/// projector: null if the file has no geometry (.msh: its entities are
/// discrete, gmsh cannot project onto them — load the .geo instead). It owns
/// its gmsh model (the mesh is dropped from it, the CAD kept) and stays valid
/// across later loads: every load gets a gmsh model of its own, named
/// contactmg_<pid>_<n> (so the same .geo loaded twice with different
/// parameters gives two independent projectors). Loading the very same file
/// with the same parameters again shares the model.
struct LoadedMesh {
  Mesh mesh;
  std::unique_ptr<BoundaryProjector> projector;
};

/// Throws std::runtime_error naming the file for: missing file, gmsh errors
/// (syntax errors, failed meshing), no 2D/3D elements, unsupported or mixed
/// element types, an entity in two top-dimensional physical groups, and
/// invalid meshes (see validate_mesh: non-finite coordinates, inverted or
/// degenerate cells, coincident nodes inside one connected body). Nodes,
/// cells and facets are named by the file's tags (Mesh::node_file_tag, ...).
LoadedMesh load_mesh(const std::string& path, const MeshReadOptions& options = {});

/// The triangles of a surface mesh: every 3-node triangle of the model
/// (a .msh, or a .geo meshed in its dimension: the boundary triangles of a
/// volume, the triangles of a surface model), with its nodes (only those
/// used, ascending gmsh tag; file_tags keeps the tags for messages).
struct SurfaceTriangles {
  std::vector<Point> points;
  std::vector<std::array<int, 3>> triangles;
  std::vector<std::size_t> file_tags;
};

/// Throws std::runtime_error naming the file for what load_mesh refuses
/// and for a model without triangles or with other surface elements
/// (quadrangles, second-order triangles).
SurfaceTriangles read_surface_triangles(const std::string& path, const MeshReadOptions& options = {});

/// Mesh `input` (.geo, or read a .msh) with gmsh and write it as an ASCII
/// .msh 4.1 file to `output` (only physical elements, gmsh's default).
void convert_to_msh(const std::string& input, const std::string& output, const MeshReadOptions& options = {});

}  // namespace cmg::grid
