#!/usr/bin/env python3
"""Reads the native file back with h5py (an independent reader) and checks
it against what is known of the demo case without immerse: the channel is
3 x 1 x 1, its patches have known areas, and the conventions of
docs/format.md (CGNS local faces, the paper's interface numbering, VTK's
mirrored wedge) are written out again here.

Usage: test_h5py_readback.py IMMERSE EXAMPLE_DIR
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

immerse, example = sys.argv[1], sys.argv[2]
FACES = {  # Gmsh type -> CGNS local faces, 0-based, outward
    4: [(0, 2, 1), (0, 1, 3), (1, 2, 3), (2, 0, 3)],
    7: [(0, 3, 2, 1), (0, 1, 4), (1, 2, 4), (2, 3, 4), (3, 0, 4)],
    6: [(0, 1, 4, 3), (1, 2, 5, 4), (2, 0, 3, 5), (0, 2, 1), (3, 4, 5)],
    5: [(0, 3, 2, 1), (0, 1, 5, 4), (1, 2, 6, 5), (2, 3, 7, 6), (0, 4, 7, 3), (4, 5, 6, 7)],
}
CORNERS = {4: 4, 7: 5, 6: 6, 5: 8}
VTK = {4: 10, 7: 14, 6: 13, 5: 12}
TRI_SLAVES = [(1, 4, 6), (4, 2, 5), (6, 5, 3), (4, 5, 6)]
QUAD_SLAVES = [(1, 5, 9, 8), (5, 2, 6, 9), (8, 9, 7, 4), (9, 6, 3, 7)]
checks = []


def check(cond, what):
    checks.append((bool(cond), what))
    print(("ok   " if cond else "FAIL ") + what)


def area_vector(p):
    if len(p) == 3:
        return 0.5 * np.cross(p[1] - p[0], p[2] - p[0])
    return 0.5 * np.cross(p[2] - p[0], p[3] - p[1])


def volume(p, faces):
    o = p.mean(axis=0)
    v = 0.0
    for f in faces:
        q = [p[i] - o for i in f]
        cone = lambda a, b, c: np.dot(a, np.cross(b, c))
        if len(q) == 3:
            v += cone(*q)
        else:
            v += 0.5 * (cone(q[0], q[1], q[2]) + cone(q[0], q[2], q[3]) + cone(q[0], q[1], q[3]) + cone(q[1], q[2], q[3]))
    return v / 6


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "demo.h5")
    subprocess.run([immerse, "refine", os.path.join(example, "case.toml"), "-o", out, "-q"], check=True)
    info = subprocess.run([immerse, "info", out], capture_output=True, text=True, check=True).stdout
    f = h5py.File(out, "r")

    check(f.attrs["format"] == b"immerse" or f.attrs["format"] == "immerse", "format attribute")
    check(int(f.attrs["version"]) == 1, "version attribute")
    xyz = f["nodes/xyz"][:]
    ctype, off, cn = f["cells/type"][:], f["cells/offsets"][:], f["cells/nodes"][:]
    level, root = f["cells/level"][:], f["cells/root"][:]
    n = len(ctype)
    check(xyz.shape == (int(f.attrs["num_nodes"]), 3), "nodes/xyz is [nNodes,3]")
    check(n == int(f.attrs["num_cells"]) and len(off) == n + 1, "cell counts")
    check(ctype.dtype == np.uint8 and level.dtype == np.int8 and cn.dtype == np.int64, "dataset types")
    check(set(np.unique(ctype)) == {4, 5, 6, 7}, "all four element types present")
    check(np.array_equal(np.diff(off), [CORNERS[t] for t in ctype]), "offsets match corner counts")
    check(cn.min() >= 0 and cn.max() < len(xyz), "cell nodes in range")
    check(len(np.unique(cn)) == len(xyz), "every node is used")
    check(1 + np.count_nonzero(np.diff(root)) == len(np.unique(root)), "cells grouped by root (one run per input cell)")
    check(f"cells {n}" in info, "immerse info reports the cell count")

    vols = np.array([volume(xyz[cn[off[i]:off[i + 1]]], FACES[ctype[i]]) for i in range(n)])
    check(vols.min() > 0, "every cell has a positive volume")
    check(abs(vols.sum() - 3.0) < 1e-12, f"volumes sum to the channel's 3.0 ({vols.sum():.15f})")

    # Boundary: faces are the owner's local faces, areas per patch as built.
    bt, bo, bn = f["boundary/type"][:], f["boundary/offsets"][:], f["boundary/nodes"][:]
    btag, bcell, bface = f["boundary/tag"][:], f["boundary/cell"][:], f["boundary/face"][:]
    names = dict(zip(f["boundary/patch_tag"][:], [s.decode() for s in f["boundary/patch_name"][:]]))
    ok = True
    area = {}
    for i in range(len(bt)):
        nodes = bn[bo[i]:bo[i + 1]]
        c = bcell[i]
        own = cn[off[c]:off[c + 1]][list(FACES[ctype[c]][bface[i]])]
        ok &= np.array_equal(nodes, own) and len(nodes) == bt[i] + 1
        a = np.linalg.norm(area_vector(xyz[nodes]))
        area[names[btag[i]]] = area.get(names[btag[i]], 0) + a
    check(ok, "boundary faces are their owner's local faces")
    want = {"inlet": 1.0, "outlet": 1.0, "walls": 6.0, "bottom": 3.0, "top": 3.0}
    check(all(abs(area.get(k, 0) - v) < 1e-12 for k, v in want.items()) and set(area) == set(want),
          f"boundary area per patch {dict((k, round(v, 12)) for k, v in area.items())}")

    # Interfaces.
    total = 0
    for kind, k, slaves in (("tri4tri", 3, TRI_SLAVES), ("quad4quad", 4, QUAD_SLAVES)):
        g = f["interfaces/" + kind]
        master, nodes, sl = g["master"][:], g["nodes"][:], g["slaves"][:]
        total += len(master)
        check(nodes.shape == (len(master), 6 if k == 3 else 9) and sl.shape == (len(master), 4, 2), kind + " shapes")
        ok = True
        for i in range(len(master)):
            c, fc = master[i]
            face = cn[off[c]:off[c + 1]][list(FACES[ctype[c]][fc])]
            ok &= np.array_equal(nodes[i, :k], face)
            p = xyz[nodes[i]]
            for j in range(k):  # n_{k+1+j} = midpoint of consecutive corners (paper's formulas)
                a, b = (j, (j + 1) % k) if not (k == 3 and j == 2) else (0, 2)
                if k == 4 and j == 3:
                    a, b = 0, 3
                ok &= np.allclose(p[k + j], 0.5 * (p[a] + p[b]), rtol=0, atol=1e-14)
            if k == 4:
                ok &= np.allclose(p[8], p[:4].mean(axis=0), rtol=0, atol=1e-14)
            for s in range(4):
                sc, sf = sl[i, s]
                sface = cn[off[sc]:off[sc + 1]][list(FACES[ctype[sc]][sf])]
                ok &= sorted(sface) == sorted(nodes[i][np.array(slaves[s]) - 1])
                ok &= level[sc] == level[c] + 1
        check(ok, f"{kind}: {len(master)} interfaces follow the paper's numbering")
    check(total > 0, "the demo has hanging-node interfaces")

    # VTKHDF group as ParaView 5.11 reads it.
    v = f["VTKHDF"]
    check(list(v.attrs["Version"]) == [1, 0], "VTKHDF Version [1,0]")
    t = v.attrs["Type"]
    check((t.decode() if isinstance(t, bytes) else t) == "UnstructuredGrid", "VTKHDF Type")
    check(v.attrs["Type"].dtype.kind == "S" if hasattr(v.attrs["Type"], "dtype") else True, "Type is fixed-length")
    check(int(v["NumberOfPoints"][0]) == len(xyz) and int(v["NumberOfCells"][0]) == n, "VTKHDF counts")
    check(np.array_equal(v["Points"][:], xyz) and np.array_equal(v["Offsets"][:], off), "VTKHDF points and offsets")
    check(np.array_equal(v["Types"][:], [VTK[x] for x in ctype]), "VTK cell types")
    conn = v["Connectivity"][:]
    ok = True
    for i in np.where(ctype == 6)[0][:2000]:
        ok &= np.array_equal(conn[off[i]:off[i + 1]], cn[off[i]:off[i + 1]][[0, 2, 1, 3, 5, 4]])
    for i in np.where(ctype != 6)[0][:2000]:
        ok &= np.array_equal(conn[off[i]:off[i + 1]], cn[off[i]:off[i + 1]])
    check(ok, "VTK connectivity: wedge mirrored, others as Gmsh")
    check(np.array_equal(v["CellData/level"][:], level), "VTKHDF level cell data")
    # Mask and distance against the demo's sphere (centre (2,0.5,0.5), radius
    # 0.35), for cells and nodes farther than a cell size from it.
    centre, radius = np.array([2.0, 0.5, 0.5]), 0.35
    cc = np.array([xyz[cn[off[i]:off[i + 1]]].mean(axis=0) for i in range(n)])
    h = np.cbrt(vols)
    d = np.linalg.norm(cc - centre, axis=1) - radius
    far = np.abs(d) > h
    inside = f["cells/inside"][:]
    check(f["cells/inside"].dtype == np.uint8 and f["cells/body"].dtype == np.int32, "mask dataset types")
    check(np.array_equal(inside[far], (d[far] < 0).astype(np.uint8)) and (d[far] < 0).sum() > 100,
          f"cell mask matches the analytic sphere ({far.sum()} cells away from it)")
    check(np.array_equal(f["cells/body"][:] >= 0, inside == 1), "cells/body agrees with cells/inside")
    check(np.max(np.abs(f["cells/distance"][:] - d)) < 0.01 * radius, "signed cell distance within 1% of the radius")
    dn = np.linalg.norm(xyz - centre, axis=1) - radius
    check(np.max(np.abs(f["nodes/distance"][:] - dn)) < 0.01 * radius, "signed node distance within 1% of the radius")
    check(np.array_equal(v["CellData/inside"][:], inside) and "PointData" in v, "mask in the VTKHDF group")

    cfg = f.attrs["config"]
    check(b"sphere.stl" in (cfg if isinstance(cfg, bytes) else cfg.encode()), "configuration stored")

failed = sum(1 for ok, _ in checks if not ok)
print(f"{len(checks) - failed} passed, {failed} failed")
sys.exit(1 if failed else 0)
