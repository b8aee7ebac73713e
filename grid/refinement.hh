// Uniform refinement of a conforming mesh and the nodal prolongation between
// the two levels, the building block of the multigrid hierarchy.
//
// Rules: red refinement of tri3 (4 children), quad4 (4) and hex8 (8); for tet4
// Bey's regular refinement (8 children: 4 corner tetrahedra and 4 from the
// inner octahedron, cut along the diagonal between the midpoints of edges
// (x0,x2) and (x1,x3) of the ordered parent), J. Bey, "Tetrahedral grid
// refinement", Computing 55 (1995) 355-378. Bey's vertex ordering of the
// children makes repeated refinement produce at most three similarity
// classes of tetrahedra per coarse cell, so the shape regularity never
// degrades. Two of Bey's inner children are negatively oriented; we swap
// their vertices 1 and 3, which keeps the cut diagonal of every later
// refinement (it joins the midpoints of edges (0,2) and (1,3)) and hence
// Bey's classes, but makes every child positively oriented.
//
// Fine node numbering: coarse nodes keep their numbers 0..n_c-1, then edge
// midpoints (in the order of number_edges), then for quad4 the cell centres,
// for hex8 the face centres (order of number_quad_faces) and then the cell
// centres. Children of cell c are cells 4c..4c+3 (8c..8c+7); children of
// facet f are facets 2f.. (line2) or 4f.. (tri3, quad4); they inherit the
// material id, boundary tag and entity.
//
// Curved boundaries: with a projector, every new node on a tagged boundary
// facet whose entity is known is moved onto that CAD entity; a node on an
// edge shared by facets of two different surfaces goes onto their common
// curve (BoundaryProjector::common_boundary), else onto the first facet's
// entity. Nodes on straight curves and planar surfaces stay exactly at the
// midpoints (the gmsh projector does not move them, whatever the kernel), so
// a square's nodes stay on the lines x = k 2^-L and data that jumps there is
// evaluated on the intended side. Limitation: only facets in physical groups are known to the mesh,
// so new nodes on boundary faces without a physical group stay where linear
// interpolation put them. The prolongation stays the P1/Q1 interpolation
// (the usual choice: moved nodes receive the interpolated coarse value).
#pragma once

#include <Eigen/SparseCore>

#include "grid/mesh.hh"

namespace cmg::grid {

class BoundaryProjector;

/// Scalar (node level) prolongation: rows = fine nodes, cols = coarse nodes,
/// row-major CSR, columns sorted within each row. Weights are the P1/Q1
/// interpolation at the fine node: 1 for old nodes, 1/2 at edge midpoints,
/// 1/4 at face centres, 1/8 at hex cell centres.
using NodeMatrix = Eigen::SparseMatrix<double, Eigen::RowMajor, int>;

struct RefinedMesh {
  Mesh mesh;
  NodeMatrix prolongation;
};

/// How the inner octahedron of a refined tetrahedron is cut.
///  bey: Bey's fixed diagonal (x0,x2)-(x1,x3) of the ordered parent; shapes
///       provably stay in three similarity classes.
///  shortest_diagonal: the shortest of the three diagonals (shapes stay
///       bounded as well, see the tests). Measured here, it gives clearly
///       better multigrid rates on deep hierarchies: Laplace two-grid rate
///       0.22 (saturated) against 0.38 (still growing) at level 5 of the
///       unit cube.
enum class TetRefinement { shortest_diagonal, bey };  // the first is the default
const char* name(TetRefinement r);

/// The projector is lent, may be null (then nothing is projected), and is
/// used only during the call. Throws std::runtime_error if a facet is not an
/// edge/face of the mesh.
RefinedMesh refine_uniformly(const Mesh& coarse, const BoundaryProjector* projector = nullptr,
                             TetRefinement tet_rule = TetRefinement::shortest_diagonal);

}  // namespace cmg::grid
