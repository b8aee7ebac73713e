// Sliding block: the box [-2,2] x [-0.5,0.5] x [0,1] meshed with a
// structured grid of 4N x N x N hexahedra (hex8; transfinite + Recombine),
// symmetric about x = 0 and y = 0. A rigid cylinder is pressed into its top
// and slid along x (sliding_cylinder_neo_hooke.toml).
// Change N with DefineConstant / -setnumber N.
// Physical surfaces: "left" (x=-2), "right" (x=2), "front" (y=-0.5),
// "back" (y=0.5), "bottom" (z=0), "top" (z=1). Physical volume: "body".
SetFactory("OpenCASCADE");
DefineConstant[ N = {2, Name "N"} ];

Box(1) = {-2, -0.5, 0, 4, 1, 1};
Transfinite Curve{:} = N + 1;
e = 1e-6;
// The curves along x get 4N cells.
Transfinite Curve{Curve In BoundingBox{-2 - e, -0.5 - e, -e, 2 + e, -0.5 + e, e}} = 4 * N + 1;
Transfinite Curve{Curve In BoundingBox{-2 - e, 0.5 - e, -e, 2 + e, 0.5 + e, e}} = 4 * N + 1;
Transfinite Curve{Curve In BoundingBox{-2 - e, -0.5 - e, 1 - e, 2 + e, -0.5 + e, 1 + e}} = 4 * N + 1;
Transfinite Curve{Curve In BoundingBox{-2 - e, 0.5 - e, 1 - e, 2 + e, 0.5 + e, 1 + e}} = 4 * N + 1;
Transfinite Surface{:};
Transfinite Volume{:};
Recombine Surface{:};
Recombine Volume{:};

Physical Surface("left", 1) = Surface In BoundingBox{-2 - e, -0.5 - e, -e, -2 + e, 0.5 + e, 1 + e};
Physical Surface("right", 2) = Surface In BoundingBox{2 - e, -0.5 - e, -e, 2 + e, 0.5 + e, 1 + e};
Physical Surface("front", 3) = Surface In BoundingBox{-2 - e, -0.5 - e, -e, 2 + e, -0.5 + e, 1 + e};
Physical Surface("back", 4) = Surface In BoundingBox{-2 - e, 0.5 - e, -e, 2 + e, 0.5 + e, 1 + e};
Physical Surface("bottom", 5) = Surface In BoundingBox{-2 - e, -0.5 - e, -e, 2 + e, 0.5 + e, e};
Physical Surface("top", 6) = Surface In BoundingBox{-2 - e, -0.5 - e, 1 - e, 2 + e, 0.5 + e, 1 + e};
Physical Volume("body", 1) = {1};
