// 3D Hertz between two deformable bodies, meshed independently (a
// non-matching interface): the hemisphere of radius 1 centred at (0,0,1)
// (curved part below, touching z = 0 at the origin) on the block
// [-1,1]x[-1,1]x[-1,0], whose mesh is `ratio` times coarser (default 1: the
// same target size, still independent meshes). Only the block's point sizes
// carry `ratio`: they used to be set for both volumes, so ratio = 2 coarsened
// the sphere as well (the "42 % too high p_max at level 2" was that coarse
// slave, edges ~0.3 at the pole, not the mortar transfer). Caveats, gmsh
// 4.8: the Threshold field does not grade the sphere near its pole (the
// degenerate point of the OCC parametrisation; edges there ~0.15, not hc),
// and at ratio = 2 it does not grade the block either (edges ~0.24 near the
// contact, not 2 hc). Nodal peak pressures on these meshes scatter by
// 10-40 % around the Hertz profile (the same with a rigid plane instead of
// the block), so check the force and the radius, and p_max loosely.
// Both meshes are graded towards the origin (Distance + Threshold fields,
// each restricted to its body). Tet4, OpenCASCADE.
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
