// Ironing (Puso & Laursen, CMAME 193 (2004), the 3D example): a slab
// [0,9] x [0,4] x [0,3] and a half-cylinder die of radius 3 whose axis runs
// along y at (xc, ., 6 + gap), its curved side down, `gap` above the slab's
// top at the line x = xc (a small gap: touching along a line, the faceted
// surfaces would overlap by round-off-sized amounts at the slab's edges). The die is 5 long (y in [-0.5, 4.5]), so it
// overhangs the slab on both sides and the slab's top (the slave) never
// meets the die's ends. Two bodies meshed independently (tetrahedra,
// non-matching at the contact); refinement projects new nodes of the die's
// curved side onto the cylinder.
// Physical surfaces: "slab_top" (z = 3), "slab_bottom" (z = 0),
// "slab_sides", "die_surface" (the curved side), "die_top" (z = 6 + gap),
// "die_ends". Physical volumes: "slab", "die".
// Parameters: h (the slab's cell size), hd (the die's), xc, gap.
SetFactory("OpenCASCADE");
DefineConstant[ h = {0.6, Name "h"} ];
DefineConstant[ hd = {0.75, Name "hd"} ];
DefineConstant[ xc = {3, Name "xc"} ];
DefineConstant[ gap = {0.01, Name "gap"} ];
zt = 6 + gap;

Box(1) = {0, 0, 0, 9, 4, 3};
Cylinder(2) = {xc, -0.5, zt, 0, 5, 0, 3};
Box(3) = {xc - 3.5, -1, zt, 7, 6, 4};
BooleanDifference{ Volume{2}; Delete; }{ Volume{3}; Delete; }

e = 1e-6;
slab() = Volume In BoundingBox{-e, -e, -e, 9 + e, 4 + e, 3 + e};
die() = Volume In BoundingBox{xc - 3 - e, -0.5 - e, 3 - e, xc + 3 + e, 4.5 + e, zt + e};
MeshSize{ PointsOf{ Volume{slab()}; } } = h;
MeshSize{ PointsOf{ Volume{die()}; } } = hd;

Physical Surface("slab_bottom", 1) = Surface In BoundingBox{-e, -e, -e, 9 + e, 4 + e, e};
Physical Surface("slab_top", 2) = Surface In BoundingBox{-e, -e, 3 - e, 9 + e, 4 + e, 3 + e};
Physical Surface("slab_sides", 3) = {Surface In BoundingBox{-e, -e, -e, e, 4 + e, 3 + e},
                                    Surface In BoundingBox{9 - e, -e, -e, 9 + e, 4 + e, 3 + e},
                                    Surface In BoundingBox{-e, -e, -e, 9 + e, e, 3 + e},
                                    Surface In BoundingBox{-e, 4 - e, -e, 9 + e, 4 + e, 3 + e}};
Physical Surface("die_top", 4) = Surface In BoundingBox{xc - 3 - e, -0.5 - e, zt - e, xc + 3 + e, 4.5 + e, zt + e};
Physical Surface("die_ends", 5) = {Surface In BoundingBox{xc - 3 - e, -0.5 - e, 3 - e, xc + 3 + e, -0.5 + e, zt + e},
                                  Surface In BoundingBox{xc - 3 - e, 4.5 - e, 3 - e, xc + 3 + e, 4.5 + e, zt + e}};
die_all() = Boundary{ Volume{die()}; };
Physical Surface("die_surface", 6) = {};
For i In {0 : #die_all() - 1}
  s = Abs(die_all(i));
  bb() = BoundingBox Surface{s};
  If (bb(5) - bb(2) > 1)  // the curved side spans z in [3, 6]; the top is flat, the ends are planes y = const
    If (bb(4) - bb(1) > 1)
      Physical Surface("die_surface", 6) += {s};
    EndIf
  EndIf
EndFor
Physical Volume("slab", 1) = {slab()};
Physical Volume("die", 2) = {die()};
