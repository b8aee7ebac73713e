// Intersection of two triangles in a plane, by Sutherland–Hodgman clipping
// of one against the three edges of the other (Puso & Laursen, CMAME 193,
// 2004, clip the same way). The mortar integration splits slave and master
// quadrilaterals into two triangles each, so that every clipped piece is
// convex and is triangulated as a fan.
//
// Why not CGAL's Triangle_2/Triangle_2 intersection: with the
// exact-predicates-inexact-constructions kernel it applies exact predicates
// to constructed (rounded) points, and when edges of the two triangles are
// nearly collinear — slave and master edges on the same grid line, which
// non-matching structured meshes produce everywhere — it returned polygons
// with wrong vertices (area lost: the tet4 patch test held to 1e-5 only).
// The exact-constructions kernel is right but made the whole coupling build
// about 4x slower. Clipping with cut points that are convex combinations of
// the clipped edge's end points is backward stable: the result is the exact
// intersection of triangles perturbed by round-off. CGAL's exact kernel
// stays the oracle: tests/test_transfer_geometry.cc compares the areas
// (to 4e-15 of the squared size on random and grid-aligned pairs).
#pragma once

#include <array>
#include <vector>

namespace cmg::transfer {

using PlanePoint = std::array<double, 2>;
using PlaneTriangle = std::array<PlanePoint, 3>;

/// Twice the signed area (positive counterclockwise).
double signed_area2(const PlaneTriangle& t);

/// Intersection of a and b (either orientation) as a counterclockwise
/// convex polygon in `out` (cleared first; up to round-off convex, it may
/// repeat a vertex). Empty if the intersection is empty, a point or a
/// segment (area below 1e-14 of the smaller triangle).
void intersect_triangles(const PlaneTriangle& a, const PlaneTriangle& b, std::vector<PlanePoint>& out);

/// Split a planar quadrilateral (vertices in order, either orientation)
/// into two triangles along a diagonal that lies inside it. Returns false if
/// neither diagonal does (self-intersecting or degenerate quadrilateral).
bool split_quadrilateral(const std::array<PlanePoint, 4>& q, std::array<PlaneTriangle, 2>& out);

}  // namespace cmg::transfer
