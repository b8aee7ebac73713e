// The square [-2,2]^2 meshed with triangles (tri3) (data/membrane_exact.toml).
// Physical curves: "bottom" (y=-2), "right" (x=2), "top" (y=2), "left" (x=-2).
// Physical surface: "body". Mesh size h (default 1; MeshReadOptions::mesh_size
// overrides it through Mesh.MeshSizeMax).
// OpenCASCADE kernel (either kernel keeps refined nodes exactly on the
// straight edges: refinement does not project onto straight curves).
SetFactory("OpenCASCADE");
DefineConstant[ h = {1.0, Name "h"} ];

Point(1) = {-2, -2, 0, h};
Point(2) = {2, -2, 0, h};
Point(3) = {2, 2, 0, h};
Point(4) = {-2, 2, 0, h};
Line(1) = {1, 2};
Line(2) = {2, 3};
Line(3) = {3, 4};
Line(4) = {4, 1};
Curve Loop(1) = {1, 2, 3, 4};
Plane Surface(1) = {1};

Physical Curve("bottom", 1) = {1};
Physical Curve("right", 2) = {2};
Physical Curve("top", 3) = {3};
Physical Curve("left", 4) = {4};
Physical Surface("body", 1) = {1};
