// Hostile input: the bottom face of the platen alone, an open surface.
SetFactory("OpenCASCADE");
Rectangle(1) = {-2, -2, 1, 4, 4};
MeshSize{PointsOf{Surface{1};}} = 2;
