#!/usr/bin/env python3
"""Writes a closed binary STL of a circular cylinder along y (outward normals).

Usage: make_cylinder_stl.py OUT.stl [--radius 0.5] [--centre x,z] [--y0 -0.5] [--y1 1.5] [--segments 256]
The default spans y in [-0.5, 1.5]: past a one-cell span [0, 1], so that the
surface crosses every cell along it. Needs no packages.
"""
import argparse
import math
import struct


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--radius", type=float, default=0.5)
    ap.add_argument("--centre", default="0,0")
    ap.add_argument("--y0", type=float, default=-0.5)
    ap.add_argument("--y1", type=float, default=1.5)
    ap.add_argument("--segments", type=int, default=256)
    a = ap.parse_args()
    cx, cz = (float(v) for v in a.centre.split(","))
    n = a.segments
    ring = [(cx + a.radius * math.cos(2 * math.pi * i / n), cz + a.radius * math.sin(2 * math.pi * i / n)) for i in range(n)]
    tris = []
    for i in range(n):
        (x0, z0), (x1, z1) = ring[i], ring[(i + 1) % n]
        # Side: outward for a ring running counter-clockwise in (x, z) seen from -y.
        tris.append(((x0, a.y0, z0), (x1, a.y1, z1), (x1, a.y0, z1)))
        tris.append(((x0, a.y0, z0), (x0, a.y1, z0), (x1, a.y1, z1)))
        tris.append(((cx, a.y0, cz), (x0, a.y0, z0), (x1, a.y0, z1)))
        tris.append(((cx, a.y1, cz), (x1, a.y1, z1), (x0, a.y1, z0)))
    vol = sum(t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1]) - t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0])
              + t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0]) for t in tris)
    if vol < 0:
        tris = [(t[0], t[2], t[1]) for t in tris]
    with open(a.out, "wb") as f:
        f.write(b"immerse cylinder".ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<12fH", 0, 0, 0, *t[0], *t[1], *t[2], 0))


if __name__ == "__main__":
    main()
