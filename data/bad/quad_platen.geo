// Hostile input: the platen box with quadrangles on its surface (recombined),
// not a triangulated surface.
SetFactory("OpenCASCADE");
Box(1) = {-2, -2, 1, 4, 4, 2};
Transfinite Curve{:} = 3;
Transfinite Surface{:};
Recombine Surface{:};
Mesh 2;
