#!/usr/bin/env python3
"""Write a closed circular cylinder (side and two flat caps) as an ASCII STL
file (standard library only).

The side is SEGMENTS rectangles split into two triangles each, the caps are
fans around their centres, so the surface has 4 * SEGMENTS facets. The
vertices lie on the circle of radius RADIUS: the polygonal cylinder lies
inside the round one, by at most R (1 - cos(pi / SEGMENTS)). One vertex
line is at the bottom (the direction -z turned about the axis), so a
cylinder with a horizontal axis rests on that line. Facets are oriented
outward.

    scripts/make_cylinder_stl.py RADIUS LENGTH CX CY CZ AXIS SEGMENTS OUTPUT.stl
    scripts/make_cylinder_stl.py 0.5 2 -1.2 0 1.51 y 64 data/obstacles/cylinder_r05_y.stl
"""
import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from make_sphere_stl import write_stl  # noqa: E402


def cylinder(radius, length, centre, axis, segments):
    # (a, u, v): the axis and two directions of the cross-section, u pointing down where possible.
    frames = {"x": ((1, 0, 0), (0, 0, -1), (0, 1, 0)),
              "y": ((0, 1, 0), (0, 0, -1), (1, 0, 0)),
              "z": ((0, 0, 1), (1, 0, 0), (0, 1, 0))}
    a, u, v = frames[axis]
    points = []
    for end in (-0.5, 0.5):
        for k in range(segments):
            phi = 2 * math.pi * k / segments
            points.append(tuple(c + end * length * ai + radius * (math.cos(phi) * ui + math.sin(phi) * vi)
                                for c, ai, ui, vi in zip(centre, a, u, v)))
    bottom, top = len(points), len(points) + 1
    points.append(tuple(c - 0.5 * length * ai for c, ai in zip(centre, a)))
    points.append(tuple(c + 0.5 * length * ai for c, ai in zip(centre, a)))
    triangles = []
    for k in range(segments):
        k1 = (k + 1) % segments
        triangles += [(k, k1, segments + k1), (k, segments + k1, segments + k)]
        triangles += [(bottom, k1, k), (top, segments + k, segments + k1)]
    return points, triangles


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("radius", type=float)
    p.add_argument("length", type=float)
    p.add_argument("cx", type=float)
    p.add_argument("cy", type=float)
    p.add_argument("cz", type=float)
    p.add_argument("axis", choices=["x", "y", "z"])
    p.add_argument("segments", type=int)
    p.add_argument("output")
    args = p.parse_args()
    if args.radius <= 0 or args.length <= 0 or args.segments < 3:
        sys.exit("make_cylinder_stl.py: radius and length must be positive, segments at least 3")
    centre = (args.cx, args.cy, args.cz)
    points, triangles = cylinder(args.radius, args.length, centre, args.axis, args.segments)
    write_stl(args.output, "cylinder", points, triangles, centre)


if __name__ == "__main__":
    main()
