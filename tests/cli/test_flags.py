#!/usr/bin/env python3
"""The command line: flags alone, negative values as written, flags over the
config file, --help/--version, `immerse info`, exit codes.

Usage: test_flags.py IMMERSE EXAMPLE_DIR
"""
import os
import subprocess
import sys
import tempfile

import h5py
import numpy as np

immerse, example = sys.argv[1], sys.argv[2]
geo, stl, case = (os.path.join(example, x) for x in ("hybrid.geo", "sphere.stl", "case.toml"))
results = []


def run(*args, code=0):
    p = subprocess.run([immerse, *args], capture_output=True, text=True, timeout=300)
    if p.returncode != code:
        print(p.stdout, p.stderr)
    return p


def check(cond, what):
    results.append(bool(cond))
    print(("ok   " if cond else "FAIL ") + what)


def write_case(path, hi, cells, level, placing, out):
    """A case file: a box of hexahedra from the origin to `hi`, the sphere at
    `level` placed by the TOML line `placing`, one output."""
    with open(path, "w") as f:
        f.write(f"""[background.cartesian]
min = [0, 0, 0]
max = {hi}
cells = {cells}
[[body]]
file = "{os.path.abspath(stl)}"
level = {level}
{placing}
[output]
path = "{out}"
""")


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "a.h5")
    p = run("--version")
    check(p.returncode == 0 and p.stdout.startswith("immerse "), "--version")
    p = run("refine", "--help")
    check(p.returncode == 0 and "--box" in p.stdout, "refine --help")
    p = run(code=2)
    check(p.returncode == 2, "no subcommand: usage error, exit 2")

    # Flags only, a Cartesian box with negative bounds, a box with a minus sign.
    p = run("refine", "--cartesian", "-1,-1,-1,1,1,1", "--cells", "4,4,4",
            "--box", "-0.6,-0.6,-0.6,0,0,0", "--box-level", "1", "-o", out, "-q")
    check(p.returncode == 0 and os.path.exists(out), "negative values work as written")
    with h5py.File(out) as f:
        lv, root = f["cells/level"][:], f["cells/root"][:]
        names = sorted(s.decode() for s in f["boundary/patch_name"][:])
        # Centroids sit at +-0.25, +-0.75: only the cell at (-0.25,-0.25,-0.25) is in the box.
        check(int((lv == 1).sum()) == 8 * 1 and len(np.unique(root[lv == 1])) == 1,
              "box refines exactly the cell whose centroid is inside")
        check(names == ["xmax", "xmin", "ymax", "ymin", "zmax", "zmin"], "Cartesian patches xmin..zmax")

    # Two bodies, each with its own level, from flags.
    p = run("refine", "--mesh", geo, "--stl", stl, "--level", "1", "--stl", stl, "--level", "2", "-o", out, "-q")
    with h5py.File(out) as f:
        check(p.returncode == 0 and int(f["cells/level"][:].max()) == 2, "several --stl/--level pairs")

    # A body read from a pipe (no size to read it by): the same mesh as from the file.
    with open(stl, "rb") as src:
        piped = subprocess.run([immerse, "refine", "--mesh", geo, "--stl", "/dev/stdin", "--level", "1",
                                "-o", out, "-q"], stdin=src, capture_output=True, timeout=300)
    with h5py.File(out) as f:
        from_pipe = f["cells/level"][:]
    run("refine", "--mesh", geo, "--stl", stl, "--level", "1", "-o", out, "-q")
    with h5py.File(out) as f:
        check(piped.returncode == 0 and np.array_equal(from_pipe, f["cells/level"][:]), "an STL read from a pipe")

    # Flags override the config file: level 1 instead of the file's 3, other output.
    p = run("refine", case, "--level", "1", "-o", out, "-q")
    with h5py.File(out) as f:
        lv = f["cells/level"][:]
        cfg = f.attrs["config"]
        cfg = cfg.decode() if isinstance(cfg, bytes) else cfg
        check(p.returncode == 0 and int(lv.max()) == 1, "--level overrides the config's body level")
        check("level = 1" in cfg and "a.h5" in cfg, "stored configuration is the effective one")

    # The summary reports counts and timings.
    p = run("refine", case, "-o", out)
    check(all(s in p.stdout for s in ("cells by level and type", "Quad4Quad", "peak memory", "refine")),
          "summary with counts, interfaces, timings and memory")
    # Output is the same whatever the thread count.
    out1 = os.path.join(tmp, "t1.h5")
    run("refine", case, "-o", out1, "-q", "--threads", "1")
    with h5py.File(out) as a, h5py.File(out1) as b:
        same = all(np.array_equal(a[k][:], b[k][:]) for k in
                   ("nodes/xyz", "cells/nodes", "cells/level", "interfaces/tri4tri/nodes", "interfaces/quad4quad/slaves",
                    "cells/inside", "nodes/body", "cells/distance", "nodes/distance"))
    check(same, "1 thread and all threads give the same mesh")
    # --no-sync skips the flush before the rename, nothing else: the same
    # datasets, no temporary left beside the output, and the stored
    # configuration says so (output.sync = false, as a case file gives it).
    unsynced = os.path.join(tmp, "nosync.h5")
    p = run("refine", case, "-o", unsynced, "-q", "--no-sync")
    same, cfg = False, ""
    if p.returncode == 0:
        with h5py.File(out) as a, h5py.File(unsynced) as b:
            cfg = b.attrs["config"]
            cfg = cfg.decode() if isinstance(cfg, bytes) else cfg
            same = all(np.array_equal(a[k][:], b[k][:]) for k in
                       ("nodes/xyz", "cells/nodes", "cells/level", "interfaces/quad4quad/slaves", "cells/inside",
                        "nodes/distance"))
    left = [x for x in os.listdir(tmp) if x.startswith(".nosync.h5.tmp")]
    check(p.returncode == 0 and same and not left and "sync = false" in cfg,
          "--no-sync: the same file, renamed into place, output.sync = false stored")

    # A placement from flags equals the same placement in a case file.
    placed_flags, placed_file = os.path.join(tmp, "pf.h5"), os.path.join(tmp, "pt.h5")
    p1 = run("refine", "--cartesian", "0,0,0,2,1,1", "--cells", "8,4,4", "--stl", stl, "--level", "2",
             "--scale", "0.5", "--rotate", "0,0,1,2,0.5,0.5,-30", "--translate", "-0.9,0,0", "-o", placed_flags, "-q")
    case2 = os.path.join(tmp, "placed.toml")
    write_case(case2, [2, 1, 1], [8, 4, 4], 2,
               "placement = { scale = 0.5, rotate = { axis = [0, 0, 1], point = [2, 0.5, 0.5], angle = -30 }, "
               "translate = [-0.9, 0, 0] }", placed_file)
    p2 = run("refine", case2, "-q")
    with h5py.File(placed_flags) as a, h5py.File(placed_file) as b:
        same = all(np.array_equal(a[k][:], b[k][:]) for k in ("nodes/xyz", "cells/nodes", "cells/level", "cells/inside"))
        moved = int(a["cells/level"][:].max()) == 2 and a["cells/inside"][:].sum() > 0
    check(p1.returncode == 0 and p2.returncode == 0 and same and moved, "--scale/--rotate/--translate equal the case file's placement")
    # The "--flag=value" form places the same body as "--flag value".
    eq_form = os.path.join(tmp, "eq.h5")
    p3 = run("refine", "--cartesian", "0,0,0,2,1,1", "--cells", "8,4,4", "--stl", stl, "--level", "2",
             "--scale=0.5", "--rotate=0,0,1,2,0.5,0.5,-30", "--translate=-0.9,0,0", "-o", eq_form, "-q")
    with h5py.File(placed_flags) as a, h5py.File(eq_form) as b:
        same_eq = all(np.array_equal(a[k][:], b[k][:]) for k in ("nodes/xyz", "cells/nodes", "cells/inside"))
    check(p3.returncode == 0 and same_eq, "--translate=... equals --translate ...")
    # A body at two positions: the mesh is refined around both, and the mask
    # is of the first (the refinement's cut tests are of their union, so the
    # mask tests the cells itself): against the sphere (centre (2,0.5,0.5),
    # radius 0.35) moved by -0.5 along x, away from its surface.
    case3, swept = os.path.join(tmp, "swept.toml"), os.path.join(tmp, "swept.h5")
    write_case(case3, [3, 1, 1], [12, 4, 4], 3, "placements = [{ translate = [-0.5, 0, 0] }, { translate = [0, 0, 0] }]",
               swept)
    p4 = run("refine", case3, "-q")
    ok = False
    if p4.returncode == 0:
        with h5py.File(swept) as f:
            xyz, nodes, off = f["nodes/xyz"][:], f["cells/nodes"][:], f["cells/offsets"][:]
            cc = np.add.reduceat(xyz[nodes], off[:-1], axis=0) / np.diff(off)[:, None]
            d = np.linalg.norm(cc - np.array([1.5, 0.5, 0.5]), axis=1) - 0.35
            far = np.abs(d) > 0.25 * 3 ** 0.5 / 2 ** 3  # beyond a level-3 cell's half diagonal
            inside = f["cells/inside"][:]
            level = f["cells/level"][:]
            # Refined around the second position too: cells at level 3 near (2, 0.5, 0.5).
            second = (np.abs(np.linalg.norm(cc - np.array([2.0, 0.5, 0.5]), axis=1) - 0.35) < 0.01) & (cc[:, 0] > 2.2)
            ok = (np.array_equal(inside[far], (d[far] < 0).astype(np.uint8)) and (d[far] < 0).sum() > 20
                  and second.sum() > 0 and (level[second] == 3).all())
    check(ok, "a body at two positions: refined around both, the mask of the first")
    p = run("refine", "--cartesian", "0,0,0,1,1,1", "--cells", "2,2,2", "--translate", "1,0,0", "-o", out, code=1)
    check(p.returncode == 1 and "must follow the --stl" in p.stderr, "a placement flag without --stl is an error")

    p = run("info", out)
    check(p.returncode == 0 and "Tri4Tri" in p.stdout and "walls" in p.stdout, "immerse info")
    p = run("info", stl, code=1)
    check(p.returncode == 1 and "not an HDF5 file" in p.stderr, "immerse info on a non-HDF5 file")
    plain = os.path.join(tmp, "plain.h5")
    with h5py.File(plain, "w") as f:
        f["x"] = [1]
    p = run("info", plain, code=1)
    check(p.returncode == 1 and "not an immerse file" in p.stderr, "immerse info on a foreign HDF5 file")

print(f"{sum(results)} passed, {len(results) - sum(results)} failed")
sys.exit(0 if all(results) else 1)
