// Two boxes [0,L]x[0,0.5]x[0,1] ("lower") and [0,L]x[0.5,1]x[0,1] ("upper"),
// meshed independently (non-matching at y = 0.5): hexahedra (recombine = 1)
// or tetrahedra (transfinite, split). per_length = 0: N (lower) and M
// (upper) divisions on every edge, whatever its length; per_length = 1: N
// and M divisions per unit length (rounded up) -- for L > 1, where equal
// counts would give cells of aspect ratio 2L (a point smoother's worst case).
// For the mortar patch tests and glued examples.
// Physical surfaces: "lower_interface", "upper_interface", "left" (x = 0),
// "right" (x = L), "bottom" (y = 0), "top" (y = 1), "front" (z = 0), "back".
SetFactory("OpenCASCADE");
DefineConstant[ N = {3, Name "N"} ];
DefineConstant[ M = {7, Name "M"} ];
DefineConstant[ L = {1, Name "L"} ];
DefineConstant[ recombine = {1, Name "recombine"} ];
DefineConstant[ per_length = {0, Name "per_length"} ];
Box(1) = {0, 0, 0, L, 0.5, 1};
Box(2) = {0, 0.5, 0, L, 0.5, 1};
// OpenCASCADE orders a box's faces x-min, x-max, y-min, y-max, z-min, z-max.
f1() = Boundary{ Volume{1}; };
f2() = Boundary{ Volume{2}; };
If (per_length)
  For body In {1 : 2}
    n = (body == 1) ? N : M;
    cs() = Boundary{ Surface{ Boundary{ Volume{body}; } }; };
    For i In {0 : #cs() - 1}
      c = Abs(cs(i));
      bb() = BoundingBox Curve{c};
      len = Sqrt((bb(3) - bb(0))^2 + (bb(4) - bb(1))^2 + (bb(5) - bb(2))^2);
      Transfinite Curve{c} = Ceil(len * n - 1e-9) + 1;
    EndFor
  EndFor
Else
  Transfinite Curve{ Boundary{ Surface{f1()}; } } = N + 1;
  Transfinite Curve{ Boundary{ Surface{f2()}; } } = M + 1;
EndIf
Transfinite Surface{f1(), f2()};
If (recombine)
  Recombine Surface{f1(), f2()};
EndIf
Transfinite Volume{1, 2};
Physical Surface("left", 13) = {f1(0), f2(0)};
Physical Surface("right", 14) = {f1(1), f2(1)};
Physical Surface("bottom", 15) = {f1(2)};
Physical Surface("lower_interface", 11) = {f1(3)};
Physical Surface("upper_interface", 12) = {f2(2)};
Physical Surface("top", 16) = {f2(3)};
Physical Surface("front", 17) = {f1(4), f2(4)};
Physical Surface("back", 18) = {f1(5), f2(5)};
Physical Volume("lower", 1) = {1};
Physical Volume("upper", 2) = {2};
