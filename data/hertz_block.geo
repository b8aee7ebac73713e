// The elastic block [-1,1]x[-1,1]x[-1,0] of the two-body Hertz example, on
// its own (data/hertz_sphere_on_block_files.toml; the single-file version
// is data/hertz_sphere_on_block.geo): its top face z = 0 is touched by a
// sphere at the origin, so the mesh is graded towards the origin like
// data/hertz_hemisphere.geo (same defaults). Tet4, OpenCASCADE.
// Physical surfaces: "top" (z = 0), "bottom" (z = -1). Volume: "block".
// Mesh size: hc within r_fine of the origin, h beyond r_coarse.
SetFactory("OpenCASCADE");
DefineConstant[ h = {0.4, Name "h"} ];
DefineConstant[ hc = {0.06, Name "hc"} ];
DefineConstant[ r_fine = {0.25, Name "r_fine"} ];
DefineConstant[ r_coarse = {0.8, Name "r_coarse"} ];

Box(1) = {-1, -1, -1, 2, 2, 1};
// Point sizes h everywhere: the field alone sets the grading (no global
// size option, which would persist into later loads in the same process).
MeshSize{PointsOf{Volume{1};}} = h;

// The origin is no vertex of the box: its distance as a formula.
Field[1] = MathEval;
Field[1].F = "Sqrt(x * x + y * y + z * z)";
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = hc;
Field[2].SizeMax = h;
Field[2].DistMin = r_fine;
Field[2].DistMax = r_coarse;
Background Field = 2;

fb() = Boundary{Volume{1};};  // x-min, x-max, y-min, y-max, z-min, z-max
Physical Surface("top", 1) = {fb(5)};
Physical Surface("bottom", 2) = {fb(4)};
Physical Volume("block", 1) = {1};
