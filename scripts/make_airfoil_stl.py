#!/usr/bin/env python3
"""Writes a closed binary STL of a NACA 4-digit airfoil extruded along y.

The section lies in the x-z plane with its leading edge at the origin and
its chord along +x (length --chord); the span runs over [--y0, --y1]; the
ends are closed, the normals point outward. Needs no packages.

Usage: make_airfoil_stl.py OUT.stl [--naca 0012] [--chord 1] [--points 80]
                           [--y0 0] [--y1 0.1]
"""
import argparse
import math
import struct


def section(code, chord, n):
    m, p, t = int(code[0]) / 100, int(code[1]) / 10, int(code[2:]) / 100
    upper, lower = [], []
    for i in range(n + 1):
        x = 0.5 * (1 - math.cos(math.pi * i / n))  # cosine spacing, 0..1
        # Closed trailing edge: the last coefficient -0.1036 instead of -0.1015.
        yt = 0.0 if i == n else 5 * t * (0.2969 * math.sqrt(x) - 0.1260 * x - 0.3516 * x ** 2 + 0.2843 * x ** 3 - 0.1036 * x ** 4)
        if m > 0 and x < p:
            yc, dy = m / p ** 2 * (2 * p * x - x * x), 2 * m / p ** 2 * (p - x)
        elif m > 0:
            yc, dy = m / (1 - p) ** 2 * (1 - 2 * p + 2 * p * x - x * x), 2 * m / (1 - p) ** 2 * (p - x)
        else:
            yc, dy = 0.0, 0.0
        th = math.atan(dy)
        upper.append((chord * (x - yt * math.sin(th)), chord * (yc + yt * math.cos(th))))
        lower.append((chord * (x + yt * math.sin(th)), chord * (yc - yt * math.cos(th))))
    return upper, lower


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("out")
    ap.add_argument("--naca", default="0012")
    ap.add_argument("--chord", type=float, default=1.0)
    ap.add_argument("--points", type=int, default=80)
    ap.add_argument("--y0", type=float, default=0.0)
    ap.add_argument("--y1", type=float, default=0.1)
    a = ap.parse_args()
    up, lo = section(a.naca, a.chord, a.points)
    # The closed loop: upper surface from the trailing edge to the leading
    # edge, then the lower surface back (leading and trailing points shared).
    loop = list(reversed(up)) + lo[1:-1]
    tris = []

    def P(xz, y):
        return (xz[0], y, xz[1])

    k = len(loop)
    for i in range(k):
        a0, a1 = loop[i], loop[(i + 1) % k]
        # Side quad between y0 and y1, outward (loop runs clockwise seen from +y).
        tris.append((P(a0, a.y0), P(a1, a.y0), P(a1, a.y1)))
        tris.append((P(a0, a.y0), P(a1, a.y1), P(a0, a.y1)))
    # End caps: strips between upper and lower points at the same station.
    for i in range(a.points):
        u0, u1, l0, l1 = up[i], up[i + 1], lo[i], lo[i + 1]
        for y, flip in ((a.y0, False), (a.y1, True)):
            for t in ((P(u0, y), P(u1, y), P(l1, y)), (P(u0, y), P(l1, y), P(l0, y))):
                tris.append((t[0], t[2], t[1]) if flip else t)
    # Drop the zero-area triangles where upper and lower meet (leading and
    # trailing edge), and orient outward (positive enclosed volume).
    def area2(t):
        u = [t[1][j] - t[0][j] for j in range(3)]
        v = [t[2][j] - t[0][j] for j in range(3)]
        c = (u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0])
        return sum(x * x for x in c)
    tris = [t for t in tris if area2(t) > 0]
    vol = sum(t[0][0] * (t[1][1] * t[2][2] - t[1][2] * t[2][1]) - t[0][1] * (t[1][0] * t[2][2] - t[1][2] * t[2][0])
              + t[0][2] * (t[1][0] * t[2][1] - t[1][1] * t[2][0]) for t in tris)
    if vol < 0:
        tris = [(t[0], t[2], t[1]) for t in tris]
    with open(a.out, "wb") as f:
        f.write(("NACA %s" % a.naca).encode().ljust(80, b" "))
        f.write(struct.pack("<I", len(tris)))
        for t in tris:
            f.write(struct.pack("<12fH", 0, 0, 0, *t[0], *t[1], *t[2], 0))


if __name__ == "__main__":
    main()
