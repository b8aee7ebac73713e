// Unit square [0,1]^2 meshed with triangles (tri3).
// Physical curves: "bottom" (y=0), "right" (x=1), "top" (y=1), "left" (x=0).
// Physical surface: "body". Mesh size h (default 0.25; MeshReadOptions::mesh_size
// overrides it through Mesh.MeshSizeMax).
// OpenCASCADE kernel (either kernel keeps refined nodes exactly on the
// straight edges: refinement does not project onto straight curves).
SetFactory("OpenCASCADE");
DefineConstant[ h = {0.25, Name "h"} ];

Point(1) = {0, 0, 0, h};
Point(2) = {1, 0, 0, h};
Point(3) = {1, 1, 0, h};
Point(4) = {0, 1, 0, h};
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
