#!/usr/bin/env python3
"""The polyMesh output passes OpenFOAM's checkMesh ("Mesh OK", no failed
check) on hybrid inputs with all four element types refined by boxes and
bodies, and on a Cartesian case, including face edges split twice (levels l and
l+2 meeting at an edge); its counts
agree with the native file, walls are typed wall, and writing over an
existing polyMesh replaces it.

Usage: test_polymesh.py IMMERSE EXAMPLE_DIR
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

import h5py

immerse, example = sys.argv[1], sys.argv[2]
CHECKMESH = shutil.which("checkMesh") or "/usr/bin/checkMesh"
ENV = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")
SYSTEM = os.path.join(example, "..", "openfoam", "system")  # controlDict, fvSchemes, fvSolution
results = []


def check(cond, what):
    results.append(bool(cond))
    print(("ok   " if cond else "FAIL ") + what)


def make_case(root):
    shutil.copytree(SYSTEM, os.path.join(root, "system"))


def checkmesh(case):
    p = subprocess.run([CHECKMESH, "-case", case], capture_output=True, text=True, env=ENV, timeout=900)
    return p.returncode, p.stdout + p.stderr


def foam_count(path):
    """The number at the head of a FoamFile list."""
    with open(path) as f:
        text = f.read()
    body = text[text.index("}") + 1:]
    return int(re.search(r"^\s*(\d+)\s*$", body, re.M).group(1))


def longest_collinear_run(poly):
    """Most consecutive collinear nodes along any face: 3 means one hanging
    node on an edge, 4 or more an edge split twice."""
    import numpy as np
    def body(name):
        with open(os.path.join(poly, name)) as f:
            t = f.read()
        return t[t.index("}") + 1:]
    pts = np.array([[float(x) for x in l.strip("()").split()]
                    for l in body("points").splitlines() if l.startswith("(") and len(l) > 2])
    best = 0
    for l in body("faces").splitlines():
        m = re.match(r"(\d+)\((.*)\)", l)
        if not m or int(m.group(1)) <= 4:
            continue
        ids = [int(x) for x in m.group(2).split()]
        n = len(ids)
        p = pts[ids]
        def collinear(a, b, c):
            u, v = p[b] - p[a], p[c] - p[b]
            return np.linalg.norm(np.cross(u, v)) <= 1e-9 * np.linalg.norm(u) * np.linalg.norm(v)
        run = 2
        for k in range(2 * n):
            if collinear(k % n, (k + 1) % n, (k + 2) % n):
                run += 1
                best = max(best, min(run, n))
            else:
                run = 2
    return best


CASES = [
    ("demo (hybrid, box and sphere)", ["refine", os.path.join(example, "case.toml")]),
    ("hybrid, bbox criterion, levels 2", ["refine", "--mesh", os.path.join(example, "hybrid.geo"),
                                          "--stl", os.path.join(example, "sphere.stl"), "--level", "2",
                                          "--box", "0.2,0.1,0.1,1.2,0.9,0.9", "--box-level", "2",
                                          "--criterion", "bbox"]),
    ("cylinder on the paper-like disk, in-plane (Quad2Quad)",
     ["refine", os.path.join(example, "..", "cylinder2d", "case.toml")]),
    ("cartesian, sphere level 4", ["refine", "--cartesian", "1,-0.5,-0.5,3,1.5,1.5",
                                                       "--cells", "4,4,4", "--stl",
                                                       os.path.join(example, "sphere.stl"), "--level", "4"]),
    # One cell thick along x: refined in the plane, its cells reoriented
    # (prepare_extruded), so the box's adjacency is searched, not taken from
    # the grid; and written without the flush (--no-sync).
    ("cartesian one cell thick along x, in-plane, --no-sync",
     ["refine", "--cartesian", "1.9,-0.5,-0.5,2.1,1.5,1.5", "--cells", "1,8,8", "--stl",
      os.path.join(example, "sphere.stl"), "--level", "3", "--no-sync"]),
]

runs = []
with tempfile.TemporaryDirectory() as tmp:
    for i, (name, args) in enumerate(CASES):
        case = os.path.join(tmp, "case%d" % i)
        make_case(case)
        poly = os.path.join(case, "constant", "polyMesh")
        native = os.path.join(tmp, "native%d.h5" % i)
        p = subprocess.run([immerse, *args, "-o", poly, "-o", native, "-q"], capture_output=True, text=True)
        if p.returncode != 0:
            print(p.stderr)
        check(p.returncode == 0, name + ": written")
        rc, out = checkmesh(case)
        failed = [l for l in out.splitlines() if l.strip().startswith("***") or "Failed" in l]
        ok = rc == 0 and "Mesh OK." in out and not failed
        check(ok, name + ": checkMesh says Mesh OK with no failed check")
        if not ok:
            print(out[-4000:])
        with h5py.File(native) as f:
            ncells, nnodes = len(f["cells/type"]), len(f["nodes/xyz"])
            nbnd = len(f["boundary/tag"])
        with h5py.File(native) as f:
            ninside = int(f["cells/inside"][:].sum()) if "cells/inside" in f else 0
        zones = re.search(r"cell zones:\s+(\d+)", out)
        check(zones and int(zones.group(1)) == (1 if ninside else 0), name + ": one cellZone per body")
        if ninside:
            with open(os.path.join(poly, "cellZones")) as f:
                zt = f.read()
            zc = re.search(r"cellLabels\s+List<label>\s+(\d+)", zt)
            check(zc and int(zc.group(1)) == ninside, name + f": the zone holds the {ninside} cells inside the body")
        m = re.search(r"cells:\s+(\d+)", out)
        check(m and int(m.group(1)) == ncells, name + ": same cell count as the native file (%d)" % ncells)
        check(foam_count(os.path.join(poly, "points")) == nnodes, name + ": same node count")
        nfaces = foam_count(os.path.join(poly, "faces"))
        ninternal = foam_count(os.path.join(poly, "neighbour"))
        check(nfaces - ninternal == nbnd, name + ": boundary faces as in the native file")
        vol = re.search(r"Total volume = ([0-9.e+-]+)", out)
        print("       total volume", vol.group(1) if vol else "?")
        runs.append(longest_collinear_run(poly))
        print("       longest run of collinear face nodes:", runs[-1])

    check(max(runs) >= 4, "the cases include face edges carrying two or more hanging nodes")

    # Patch types: the demo's "walls" is a wall, the others patches.
    with open(os.path.join(tmp, "case0", "constant", "polyMesh", "boundary")) as f:
        b = f.read()
    check(re.search(r"walls\s*\{\s*type\s+wall;", b) is not None, "patch 'walls' has type wall")
    check(re.search(r"inlet\s*\{\s*type\s+patch;", b) is not None, "patch 'inlet' has type patch")

    # Writing again over an existing polyMesh replaces it, leaving no temporary.
    poly = os.path.join(tmp, "case2", "constant", "polyMesh")
    p = subprocess.run([immerse, "refine", "--cartesian", "0,0,0,1,1,1", "--cells", "2,2,2", "-o", poly, "-q"])
    # 2x2x2 hexahedra: 12 internal and 24 boundary faces.
    check(p.returncode == 0 and foam_count(os.path.join(poly, "owner")) == 36 and
          sorted(os.listdir(os.path.dirname(poly))) == ["polyMesh"],
          "an existing polyMesh is replaced, no temporary left")

print(f"{sum(results)} passed, {len(results) - sum(results)} failed")
sys.exit(0 if all(results) else 1)
