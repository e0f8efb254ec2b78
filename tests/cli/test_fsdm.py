#!/usr/bin/env python3
"""Reads the FSDM output back with h5py and compares it, cell by cell, with
the native file written by the same run (`-o demo.h5 -o demo.fsdm.h5`).
The FSDM layout is the one ONERA's Cassiopee converter reads
(shared/FORMATS.md); immerse's extras are in /Immerse (src/io/fsdm_writer.cpp).

Usage: test_fsdm.py IMMERSE EXAMPLE_DIR
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

immerse, example = sys.argv[1], sys.argv[2]
VOLUME = {"Tetra4": (4, 4), "Pyra5": (7, 5), "Prism6": (6, 6), "Hexa8": (5, 8)}  # group -> (Gmsh type, corners)
FACE = {"Tri3": (2, 3), "Quad4": (3, 4)}
checks = []


def check(cond, what):
    checks.append((bool(cond), what))
    print(("ok   " if cond else "FAIL ") + what)


def text(v):
    return v.decode() if isinstance(v, bytes) else str(v)


def is_fixed_string(obj, name):
    return obj.attrs.get_id(name).get_type().get_class() == h5py.h5t.STRING and \
        not obj.attrs.get_id(name).get_type().is_variable_str()


with tempfile.TemporaryDirectory() as tmp:
    native_path, fsdm_path = os.path.join(tmp, "demo.h5"), os.path.join(tmp, "demo.fsdm.h5")
    subprocess.run([immerse, "refine", os.path.join(example, "case.toml"), "-o", native_path,
                    "-o", fsdm_path, "-q"], check=True, timeout=600)
    check(sorted(os.listdir(tmp)) == ["demo.fsdm.h5", "demo.h5"], "one run writes both files, no temporary left")
    nat, fs = h5py.File(native_path, "r"), h5py.File(fsdm_path, "r")

    xyz = nat["nodes/xyz"][:]
    ctype, off, cn = nat["cells/type"][:], nat["cells/offsets"][:], nat["cells/nodes"][:]
    n_cells = len(ctype)

    # FSDM tree as Cassiopee reads it.
    check("FS:Mesh" in fs and int(fs["FS:Mesh"].attrs["Version"]) == 2, "/FS:Mesh with Version 2")
    uc = fs["FS:Mesh/UnstructuredCells"]
    check(int(uc["Node"].attrs["NumberOfCells"]) == len(xyz), "Node NumberOfCells = number of nodes")
    co = uc["Datasets/Coordinates"]
    check(int(co.attrs["NumberOfCells"]) == len(xyz) and int(co.attrs["NumberOfVariables"]) == 3
          and int(co.attrs["NumberOfCellTypes"]) == 1 and "SpansAllCells" in co.attrs,
          "Coordinates attributes")
    check(text(co["CellType0"].attrs["Name"]) == "Node", "Coordinates/CellType0 Name Node")
    check([text(co[f"Variable{d}"].attrs["Name"]) for d in range(3)] == ["CoordinateX", "CoordinateY", "CoordinateZ"]
          and all("DataSpecification" in co[f"Variable{d}"].attrs for d in range(3)),
          "Variable0..2 CoordinateX/Y/Z with DataSpecification")
    check(is_fixed_string(co["Variable0"], "Name") and is_fixed_string(co["CellType0"], "Name"),
          "names are fixed-length strings")
    values = co["Values"]
    check(values.dtype == np.float64 and values.shape == xyz.shape, "Values is [nNodes,3] float64")
    check(np.array_equal(values[:], xyz), "coordinates equal the native ones")

    # Volume cells: every row is the native cell its index names; every native
    # cell appears exactly once.
    ex = fs["Immerse"]
    check("Description" in ex.attrs and is_fixed_string(ex, "Description"), "Immerse group has a description")
    seen = np.zeros(n_cells, dtype=np.int64)
    for name, (gtype, k) in VOLUME.items():
        present = np.count_nonzero(ctype == gtype) > 0
        if name not in uc:
            check(not present, f"{name}: absent, and no native cell of that type")
            continue
        g = uc[name]
        c2n, idx = g["Cell2Node"][:], ex[name + "/CellIndex"][:]
        n = int(g.attrs["NumberOfCells"])
        check(c2n.shape == (n, k) and idx.shape == (n,) and n > 0, f"{name}: {n} cells, Cell2Node [n,{k}]")
        check(np.all(ctype[idx] == gtype), f"{name}: every row's native cell has Gmsh type {gtype}")
        rows = np.stack([cn[off[i]:off[i + 1]] for i in idx]) if n else np.zeros((0, k), np.int64)
        check(np.array_equal(c2n, rows), f"{name}: every row has its native cell's nodes, in order (0-based)")
        np.add.at(seen, idx, 1)
    check(np.all(seen == 1), f"every native cell appears exactly once ({n_cells} cells)")
    check(all(np.all(np.diff(ex[name + "/CellIndex"][:]) > 0) for name in VOLUME if name in uc),
          "rows of a type keep native order")

    # Boundary faces: same nodes, CADGroupID = native tag.
    bt, bo, bn, btag = (nat["boundary/" + x][:] for x in ("type", "offsets", "nodes", "tag"))
    seen = np.zeros(len(bt), dtype=np.int64)
    for name, (gtype, k) in FACE.items():
        if name not in uc:
            check(np.count_nonzero(bt == gtype) == 0, f"{name}: absent, and no native face of that type")
            continue
        g = uc[name]
        c2n, idx = g["Cell2Node"][:], ex[name + "/BoundaryFaceIndex"][:]
        cad = g["CellAttributes/CADGroupID"]
        n = int(g.attrs["NumberOfCells"])
        check(c2n.shape == (n, k) and idx.shape == (n,) and cad.shape == (n,), f"{name}: {n} boundary faces")
        check(cad.dtype == np.int32, f"{name}: CADGroupID is int32")
        check(np.all(bt[idx] == gtype), f"{name}: every row's native face has Gmsh type {gtype}")
        rows = np.stack([bn[bo[i]:bo[i + 1]] for i in idx]) if n else np.zeros((0, k), np.int64)
        check(np.array_equal(c2n, rows), f"{name}: same node lists as the native faces")
        check(np.array_equal(cad[:], btag[idx]), f"{name}: CADGroupID equals native /boundary/tag")
        np.add.at(seen, idx, 1)
    check(np.all(seen == 1), f"every native boundary face appears exactly once ({len(bt)} faces)")

    # Extras: levels, roots, patches, interface tables as in the native file.
    check(np.array_equal(ex["CellLevel"][:], nat["cells/level"][:]) and ex["CellLevel"].dtype == np.int8,
          "CellLevel equals native /cells/level")
    for extra_name, native_name in (("CellInside", "cells/inside"), ("CellBody", "cells/body"),
                                    ("CellDistance", "cells/distance"), ("NodeInside", "nodes/inside"),
                                    ("NodeBody", "nodes/body"), ("NodeDistance", "nodes/distance")):
        check(extra_name in ex and np.array_equal(ex[extra_name][:], nat[native_name][:]),
              f"{extra_name} equals native /{native_name}")
    check(np.array_equal(ex["CellRoot"][:], nat["cells/root"][:]), "CellRoot equals native /cells/root")
    check(np.array_equal(ex["PatchTag"][:], nat["boundary/patch_tag"][:])
          and list(ex["PatchName"][:]) == list(nat["boundary/patch_name"][:]), "patch tags and names")
    total = 0
    for fs_name, nat_name in (("Tri4Tri", "tri4tri"), ("Quad4Quad", "quad4quad")):
        same = all(np.array_equal(ex[f"{fs_name}/{d}"][:], nat[f"interfaces/{nat_name}/{d}"][:])
                   and ex[f"{fs_name}/{d}"].shape == nat[f"interfaces/{nat_name}/{d}"].shape
                   for d in ("master", "nodes", "slaves"))
        n = len(ex[f"{fs_name}/master"])
        total += n
        check(same, f"{fs_name}: {n} interfaces equal the native table")
    check(total > 0, "the demo has hanging-face interfaces")
    check(sum(int(uc[name].attrs["NumberOfCells"]) for name in VOLUME if name in uc) == n_cells
          and sum(int(uc[name].attrs["NumberOfCells"]) for name in FACE if name in uc) == len(bt),
          "NumberOfCells attributes add up to the native counts")
    nat.close()
    fs.close()

failed = sum(1 for ok, _ in checks if not ok)
print(f"{len(checks) - failed} passed, {failed} failed")
sys.exit(1 if failed else 0)
