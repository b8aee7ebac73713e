// Two solid hemispheres of radius 1 touching at the origin, curved sides
// facing: the upper one centred at (0,0,1 + gap) with its flat face at
// z = 1 + gap, the lower one centred at (0,0,-1) with its flat face at
// z = -1. Two bodies meshed independently (tetrahedra; sizes h and hl:
// non-matching at the contact). Refinement projects new boundary nodes
// onto the spheres.
// Physical surfaces: "upper_curved", "upper_flat", "lower_curved",
// "lower_flat". Physical volumes: "upper", "lower".
SetFactory("OpenCASCADE");
DefineConstant[ h = {0.3, Name "h"} ];
DefineConstant[ hl = {0.4, Name "hl"} ];
DefineConstant[ gap = {0.0, Name "gap"} ];

zu = 1 + gap;
Sphere(1) = {0, 0, zu, 1, -Pi / 2, 0, 2 * Pi};
Sphere(2) = {0, 0, -1, 1, 0, Pi / 2, 2 * Pi};
MeshSize{PointsOf{Volume{1};}} = h;
MeshSize{PointsOf{Volume{2};}} = hl;

e = 1e-6;
Physical Surface("upper_flat", 2) = Surface In BoundingBox{-1 - e, -1 - e, zu - e, 1 + e, 1 + e, zu + e};
Physical Surface("lower_flat", 4) = Surface In BoundingBox{-1 - e, -1 - e, -1 - e, 1 + e, 1 + e, -1 + e};
up() = Boundary{Volume{1};};
Physical Surface("upper_curved", 1) = {up()};
Physical Surface("upper_curved", 1) -= {Physical Surface{2}};
low() = Boundary{Volume{2};};
Physical Surface("lower_curved", 3) = {low()};
Physical Surface("lower_curved", 3) -= {Physical Surface{4}};
Physical Volume("upper", 1) = {1};
Physical Volume("lower", 2) = {2};
