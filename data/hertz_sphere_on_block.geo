// 3D Hertz between two deformable bodies, meshed independently (a
// non-matching interface): the hemisphere of radius 1 centred at (0,0,1)
// (curved part below, touching z = 0 at the origin) on the block
// [-1,1]x[-1,1]x[-1,0], whose mesh is `ratio` times coarser (default 1: the
// same target size, still independent meshes). Only the block's point sizes
// carry `ratio`: they used to be set for both volumes, so ratio = 2 coarsened
// the sphere as well (the "42 % too high p_max at level 2" was that coarse
// slave, edges ~0.3 at the pole, not the mortar transfer).
// Both meshes are graded towards the origin (Distance + Threshold fields,
// each restricted to its body: volume, surfaces and their curves). The
// restriction used to leave out the curves: Restrict sets no size on an
// entity it does not list (the point sizes h apply), so the sphere's seam
// (the curve from the pole, i.e. the contact point, to the equator) got 4
// segments of 0.39 and the
// sphere's edges within r < 0.15 of the pole were 0.17 on average (0.06 on
// the block), the contact radius 0.017-0.018 too large on levels 1-3.
// Now, level 0 (ratio 1): sphere and block edges within r < 0.25 of the
// origin 0.059 / 0.060 on average (hc = 0.06), the sphere's mesh the same as
// data/hertz_hemisphere.geo's; level L: hc / 2^L (0.0074 at level 3).
// Caveat, gmsh 4.8: at ratio = 2 the block is not graded (its edges near the
// contact ~0.25, not 2 hc = 0.12: its boundary curves, size 2 h = 0.8, are
// too coarse for the surface mesher to find the fine zone; the same with
// data/hertz_block.geo at h = 0.8). Nodal peak pressures there scatter by
// up to 30 % around the Hertz profile, so check the force and the radius,
// and p_max loosely. Tet4, OpenCASCADE; the sphere's pole (its contact
// point) is a vertex of the CAD model and so a mesh node.
// Physical surfaces: "sphere_contact", "sphere_top" (z = 1), "block_top"
// (z = 0), "block_bottom" (z = -1). Volumes: "sphere", "block".
SetFactory("OpenCASCADE");
DefineConstant[ h = {0.4, Name "h"} ];
DefineConstant[ hc = {0.06, Name "hc"} ];
DefineConstant[ ratio = {1, Name "ratio"} ];
DefineConstant[ r_fine = {0.25, Name "r_fine"} ];
DefineConstant[ r_coarse = {0.8, Name "r_coarse"} ];

Sphere(1) = {0, 0, 1, 1, -Pi / 2, 0, 2 * Pi};
Box(2) = {-1, -1, -1, 2, 2, 1};
MeshSize{PointsOf{Volume{1};}} = h;
MeshSize{PointsOf{Volume{2};}} = ratio * h;

e = 1e-6;
pole() = Point In BoundingBox{-e, -e, -e, e, e, e};
Field[1] = Distance;
Field[1].PointsList = {pole()};
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = hc;
Field[2].SizeMax = h;
Field[2].DistMin = r_fine;
Field[2].DistMax = r_coarse;
Field[3] = Restrict;
Field[3].InField = 2;
Field[3].VolumesList = {1};
Field[3].SurfacesList = {Boundary{Volume{1};}};
// The curves too: on an entity Restrict does not list it sets no size (the
// point sizes h apply), and the sphere's seam curve runs from the pole (the
// contact point) up to the equator -- meshed with h, it kept the surface
// coarse there.
Field[3].CurvesList = {Boundary{Surface{Boundary{Volume{1};}};}};
Field[4] = Threshold;
Field[4].InField = 1;
Field[4].SizeMin = ratio * hc;
Field[4].SizeMax = ratio * h;
Field[4].DistMin = r_fine;
Field[4].DistMax = r_coarse;
Field[5] = Restrict;
Field[5].InField = 4;
Field[5].VolumesList = {2};
Field[5].SurfacesList = {Boundary{Volume{2};}};
Field[5].CurvesList = {Boundary{Surface{Boundary{Volume{2};}};}};
Field[6] = Min;
Field[6].FieldsList = {3, 5};
Background Field = 6;

fb() = Boundary{Volume{2};};  // x-min, x-max, y-min, y-max, z-min, z-max
Physical Surface("sphere_top", 2) = Surface In BoundingBox{-1 - e, -1 - e, 1 - e, 1 + e, 1 + e, 1 + e};
fs() = Boundary{Volume{1};};
Physical Surface("sphere_contact", 1) = {fs()};
Physical Surface("sphere_contact", 1) -= {Physical Surface{2}};
Physical Surface("block_top", 3) = {fb(5)};
Physical Surface("block_bottom", 4) = {fb(4)};
Physical Volume("sphere", 1) = {1};
Physical Volume("block", 2) = {2};
