#!/usr/bin/python3
"""Writes a closed binary STL of a circular cylinder along z, with near-uniform
triangles on its side (rings x segments) and fan-triangulated caps.

Usage: make_cylinder_z_stl.py OUT.stl [--radius 0.5] [--centre x,y] [--z0 -0.25]
       [--z1 1.25] [--segments 628] [--rings 350]
The defaults give 440,856 triangles of about 5e-3 (the paper's cylinder has
440,070 of characteristic length 5e-3). The caps are meant to lie outside the
mesh, so that the side crosses the whole span as in the paper's 2D case and the
surface is still closed (the mask needs an inside). Needs numpy.
"""
import argparse

import numpy as np


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--radius", type=float, default=0.5)
    ap.add_argument("--centre", default="0,0")
    ap.add_argument("--z0", type=float, default=-0.25)
    ap.add_argument("--z1", type=float, default=1.25)
    ap.add_argument("--segments", type=int, default=628)
    ap.add_argument("--rings", type=int, default=350)
    a = ap.parse_args()
    cx, cy = (float(v) for v in a.centre.split(","))
    n, m = a.segments, a.rings
    t = 2 * np.pi * np.arange(n) / n
    x, y = cx + a.radius * np.cos(t), cy + a.radius * np.sin(t)
    z = np.linspace(a.z0, a.z1, m + 1)
    # Vertex (i, k): segment i, ring k. Counter-clockwise seen from +z, so
    # (i,k) (i+1,k) (i+1,k+1) faces outward.
    p = np.empty((m + 1, n, 3))
    p[:, :, 0], p[:, :, 1], p[:, :, 2] = x[None, :], y[None, :], z[:, None]
    i = np.arange(n)
    j = (i + 1) % n
    a0, a1 = p[:-1][:, i], p[:-1][:, j]  # ring k
    b0, b1 = p[1:][:, i], p[1:][:, j]    # ring k+1
    side = np.concatenate([np.stack([a0, a1, b1], axis=2), np.stack([a0, b1, b0], axis=2)]).reshape(-1, 3, 3)
    c0 = np.broadcast_to([cx, cy, a.z0], (n, 3))
    c1 = np.broadcast_to([cx, cy, a.z1], (n, 3))
    bottom = np.stack([c0, p[0, j], p[0, i]], axis=1)    # normal -z
    top = np.stack([c1, p[-1, i], p[-1, j]], axis=1)     # normal +z
    tri = np.concatenate([side, bottom, top])
    nrm = np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0])
    nrm /= np.linalg.norm(nrm, axis=1)[:, None]
    rec = np.zeros(len(tri), dtype=[("n", "<f4", 3), ("v", "<f4", 9), ("attr", "<u2")])
    rec["n"], rec["v"] = nrm, tri.reshape(-1, 9)
    with open(a.out, "wb") as f:
        f.write(b"immerse cylinder along z".ljust(80, b" "))
        f.write(np.uint32(len(tri)).tobytes())
        f.write(rec.tobytes())
    print(f"{a.out}: {len(tri)} triangles")


if __name__ == "__main__":
    main()
