// Bad contact surfaces in 2D, for the [[contact.pair]] input tests
// (tests/test_apps_mortar.cc): two squares glued through a shared edge
// (conformal, so "glued_edge" consists of interior facets) and a third
// square touching the upper one at its corner (1, 2); physical groups of
// every dimension. "fold" is the top of the upper square and the bottom of
// the corner square: outward normals +y and −y, meeting at (1, 2).
SetFactory("OpenCASCADE");
Rectangle(1) = {0, 0, 0, 1, 1};
Rectangle(2) = {0, 1, 0, 1, 1};
Rectangle(3) = {1, 2, 0, 1, 1};
BooleanFragments{ Surface{1, 2, 3}; Delete; }{}
Mesh.MeshSizeMax = 0.25;
e = 1e-6;
Physical Surface("lower", 1) = {1};
Physical Surface("upper", 2) = {2};
Physical Surface("corner_square", 3) = {3};
Physical Curve("upper_top", 11) = Curve In BoundingBox{-e, 2 - e, -e, 1 + e, 2 + e, e};
Physical Curve("lower_bottom", 12) = Curve In BoundingBox{-e, -e, -e, 1 + e, e, e};
Physical Curve("glued_edge", 13) = Curve In BoundingBox{-e, 1 - e, -e, 1 + e, 1 + e, e};
Physical Curve("fold", 14) = {Curve In BoundingBox{-e, 2 - e, -e, 1 + e, 2 + e, e},
                              Curve In BoundingBox{1 - e, 2 - e, -e, 2 + e, 2 + e, e}};
Physical Point("tip", 21) = Point In BoundingBox{-e, 2 - e, -e, e, 2 + e, e};
