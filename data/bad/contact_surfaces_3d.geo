// Bad contact surfaces in 3D, for the [[contact.pair]] input tests
// (tests/test_apps_mortar.cc): the unit box "block", a box "edge_box" that
// touches it along the edge x = 1, z = 1 (conformal there) and a box "base"
// glued below it through a shared face (conformal, so "glued_face" consists
// of interior facets); physical groups of every dimension. "fold" is the
// top of block and the bottom of edge_box: outward normals +z and −z,
// meeting at that edge.
SetFactory("OpenCASCADE");
Box(1) = {0, 0, 0, 1, 1, 1};
Box(2) = {1, 0, 1, 1, 1, 1};
Box(3) = {0, 0, -1, 1, 1, 1};
BooleanFragments{ Volume{1, 2, 3}; Delete; }{}
Mesh.MeshSizeMax = 0.5;
e = 1e-6;
Physical Volume("block", 1) = {1};
Physical Volume("edge_box", 2) = {2};
Physical Volume("base", 3) = {3};
Physical Surface("top", 11) = Surface In BoundingBox{-e, -e, 1 - e, 1 + e, 1 + e, 1 + e};
Physical Surface("edge_box_bottom", 12) = Surface In BoundingBox{1 - e, -e, 1 - e, 2 + e, 1 + e, 1 + e};
Physical Surface("fold", 13) = {Surface In BoundingBox{-e, -e, 1 - e, 1 + e, 1 + e, 1 + e},
                                Surface In BoundingBox{1 - e, -e, 1 - e, 2 + e, 1 + e, 1 + e}};
Physical Surface("glued_face", 14) = Surface In BoundingBox{-e, -e, -e, 1 + e, 1 + e, e};
Physical Curve("top_edge", 21) = Curve In BoundingBox{-e, -e, 1 - e, 1 + e, e, 1 + e};
Physical Point("corner", 31) = Point In BoundingBox{-e, -e, 1 - e, e, e, 1 + e};
