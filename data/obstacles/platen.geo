// The rigid platen of data/compression_neo_hooke_stl.toml as a gmsh
// model: the box [-2,2] x [-2,2] x [1,3], whose bottom face is the plane
// z = 1. Used as obstacle.type = "surface": gmsh meshes it, and the
// triangles of its boundary are the obstacle's closed surface.
SetFactory("OpenCASCADE");
Box(1) = {-2, -2, 1, 4, 4, 2};
MeshSize{PointsOf{Volume{1};}} = 2;
