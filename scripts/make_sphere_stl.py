#!/usr/bin/env python3
"""Write an icosphere as an ASCII STL file (standard library only).

The icosahedron is subdivided `subdivisions` times (each triangle into four,
edge midpoints projected to the sphere), so the surface has 20 * 4**s facets
and 10 * 4**s + 2 vertices, all on the sphere: the polyhedron lies inside the
ball, by at most R (1 - cos theta) for its largest edge angle theta. Facets are
oriented outward (counter-clockwise seen from outside), as contact/
surface_obstacle.hh expects (an inward file would be flipped on reading).

    scripts/make_sphere_stl.py RADIUS CX CY CZ SUBDIVISIONS OUTPUT.stl
    scripts/make_sphere_stl.py 1 0 0 0 3 data/obstacles/sphere_r1_s3.stl
"""
import argparse
import math
import sys


def icosphere(radius, centre, subdivisions):
    phi = (1 + math.sqrt(5)) / 2
    raw = [(-1, phi, 0), (1, phi, 0), (-1, -phi, 0), (1, -phi, 0),
           (0, -1, phi), (0, 1, phi), (0, -1, -phi), (0, 1, -phi),
           (phi, 0, -1), (phi, 0, 1), (-phi, 0, -1), (-phi, 0, 1)]

    def unit(p):
        n = math.sqrt(sum(c * c for c in p))
        return tuple(c / n for c in p)

    points = [unit(p) for p in raw]
    triangles = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11),
                 (1, 5, 9), (5, 11, 4), (11, 10, 2), (10, 7, 6), (7, 1, 8),
                 (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9),
                 (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(subdivisions):
        middle = {}

        def mid(a, b):
            key = (min(a, b), max(a, b))
            if key not in middle:
                middle[key] = len(points)
                points.append(unit(tuple((x + y) / 2 for x, y in zip(points[a], points[b]))))
            return middle[key]

        finer = []
        for a, b, c in triangles:
            ab, bc, ca = mid(a, b), mid(b, c), mid(c, a)
            finer += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        triangles = finer
    points = [tuple(c + radius * x for c, x in zip(centre, p)) for p in points]
    return points, triangles


def sub(a, b):
    return tuple(x - y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def write_stl(path, name, points, triangles, centre):
    lines = [f"solid {name}"]
    for t in triangles:
        a, b, c = (points[i] for i in t)
        n = cross(sub(b, a), sub(c, a))
        if sum(x * y for x, y in zip(n, sub(a, centre))) < 0:  # orient outward
            b, c = c, b
            n = tuple(-x for x in n)
        length = math.sqrt(sum(x * x for x in n))
        n = tuple(x / length for x in n)
        lines.append("  facet normal {!r} {!r} {!r}".format(*n))
        lines.append("    outer loop")
        for p in (a, b, c):
            lines.append("      vertex {!r} {!r} {!r}".format(*p))  # repr: round-trips exactly
        lines.append("    endloop")
        lines.append("  endfacet")
    lines.append(f"endsolid {name}")
    with open(path, "w", encoding="ascii") as f:
        f.write("\n".join(lines) + "\n")


def main(argv):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("radius", type=float)
    parser.add_argument("cx", type=float)
    parser.add_argument("cy", type=float)
    parser.add_argument("cz", type=float)
    parser.add_argument("subdivisions", type=int)
    parser.add_argument("output")
    args = parser.parse_args(argv)
    if not (args.radius > 0 and math.isfinite(args.radius)):
        parser.error("the radius must be positive")
    if not 0 <= args.subdivisions <= 8:
        parser.error("subdivisions must be in 0..8 (8: 1.3 million facets)")
    centre = (args.cx, args.cy, args.cz)
    points, triangles = icosphere(args.radius, centre, args.subdivisions)
    name = f"icosphere_r{args.radius:g}_c{args.cx:g}_{args.cy:g}_{args.cz:g}_s{args.subdivisions}"
    write_stl(args.output, name, points, triangles, centre)
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
