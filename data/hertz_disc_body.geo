// One half disc of radius 1 for two-body Hertz examples with one mesh file
// per body (data/hertz_two_cylinders_files.toml uses this file twice): the
// same construction, point for point, as either body of
// data/hertz_two_cylinders.geo, so that the two runs mesh identically.
//   side = 1:  centre (0, 1), arc below (the upper body of that file);
//   side = -1: centre (0, -1), arc above (the lower body).
// Both touch y = 0 at the origin. Built-in kernel, tri3.
// Physical curves: "contact" (the arc), "flat" (y = +-1). Surface: "body".
// Parameters: side, h (far size), hc (size at the contact point), ratio
// (all sizes times ratio, as for the lower body of hertz_two_cylinders.geo).
DefineConstant[ side = {1, Name "side"} ];
DefineConstant[ h = {0.25, Name "h"} ];
DefineConstant[ hc = {0.03, Name "hc"} ];
DefineConstant[ ratio = {1, Name "ratio"} ];

Point(1) = {0, side, 0, ratio * h};
Point(2) = {-1, side, 0, ratio * h};
Point(3) = {0, 0, 0, ratio * hc};
Point(4) = {1, side, 0, ratio * h};
Point(5) = {-Sin(Pi/8), side * (1 - Cos(Pi/8)), 0, 2 * ratio * hc};
Point(6) = {Sin(Pi/8), side * (1 - Cos(Pi/8)), 0, 2 * ratio * hc};
Circle(1) = {2, 1, 5};
Circle(2) = {5, 1, 3};
Circle(3) = {3, 1, 6};
Circle(4) = {6, 1, 4};
Line(5) = {4, 2};
If (side > 0)
  Curve Loop(1) = {1, 2, 3, 4, 5};
Else
  Curve Loop(1) = {-5, -4, -3, -2, -1};  // counterclockwise
EndIf
Plane Surface(1) = {1};

Physical Curve("contact", 1) = {1, 2, 3, 4};
Physical Curve("flat", 2) = {5};
Physical Surface("body", 1) = {1};
