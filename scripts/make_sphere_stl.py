#!/usr/bin/env python3
"""Writes a binary STL of a sphere (a subdivided icosahedron), outward normals.

Usage: make_sphere_stl.py OUT.stl [--centre x,y,z] [--radius r] [--subdivisions n]
Used to make the demo's body (examples/hybrid/sphere.stl); needs no packages.
"""
import argparse
import math
import struct


def icosphere(n):
    t = (1 + 5 ** 0.5) / 2
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    v = [tuple(c / math.sqrt(sum(x * x for x in p)) for c in p) for p in v]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4),
         (11, 10, 2), (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8),
         (3, 8, 9), (4, 9, 5), (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    for _ in range(n):
        mid = {}

        def m(a, b):
            k = (min(a, b), max(a, b))
            if k not in mid:
                p = [(x + y) / 2 for x, y in zip(v[a], v[b])]
                r = math.sqrt(sum(x * x for x in p))
                v.append(tuple(x / r for x in p))
                mid[k] = len(v) - 1
            return mid[k]
        g = []
        for a, b, c in f:
            ab, bc, ca = m(a, b), m(b, c), m(c, a)
            g += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        f = g
    return v, f


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--centre", default="0,0,0")
    ap.add_argument("--radius", type=float, default=1.0)
    ap.add_argument("--subdivisions", type=int, default=3)
    a = ap.parse_args()
    c = [float(x) for x in a.centre.split(",")]
    v, f = icosphere(a.subdivisions)
    with open(a.out, "wb") as out:
        out.write(b"immerse sphere".ljust(80, b" "))
        out.write(struct.pack("<I", len(f)))
        for tri in f:
            p = [[c[k] + a.radius * v[i][k] for k in range(3)] for i in tri]
            n = [sum(v[i][k] for i in tri) / 3 for k in range(3)]
            out.write(struct.pack("<12fH", *n, *p[0], *p[1], *p[2], 0))


if __name__ == "__main__":
    main()
