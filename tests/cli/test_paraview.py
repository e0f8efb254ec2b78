#!/usr/bin/env python3
"""ParaView 5.11 opens the native file as it is (VTKHDF reader): same cells
and points as the native datasets, level and root as cell data, every cell
(the mirrored wedges too) with a positive volume, summing to the channel's.

Usage: test_paraview.py IMMERSE EXAMPLE_DIR
"""
import os
import re
import shutil
import subprocess
import sys
import tempfile

import h5py

immerse, example = sys.argv[1], sys.argv[2]
here = os.path.dirname(os.path.abspath(__file__))
results = []


def check(cond, what):
    results.append(bool(cond))
    print(("ok   " if cond else "FAIL ") + what)


pvbatch = shutil.which("pvbatch") or "/usr/bin/pvbatch"
with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "demo.h5")
    subprocess.run([immerse, "refine", os.path.join(example, "case.toml"), "-o", out, "-q"], check=True)
    with h5py.File(out) as f:
        ncells, nnodes = len(f["cells/type"]), len(f["nodes/xyz"])
        nprisms = int((f["cells/type"][:] == 6).sum())
    p = subprocess.run([pvbatch, os.path.join(here, "paraview_volumes.py"), out],
                       capture_output=True, text=True, timeout=600, cwd=tmp)
    text = p.stdout + p.stderr
    print(text.strip())
    m = re.search(r"cells (\d+) points (\d+)", text)
    check(p.returncode == 0 and m is not None, "pvbatch read the file")
    check(m and int(m.group(1)) == ncells and int(m.group(2)) == nnodes,
          f"ParaView sees {ncells} cells and {nnodes} points")
    arrays = re.search(r"arrays (\S+)", text)
    check(arrays and {"level", "root"} <= set(arrays.group(1).split(",")), "level and root are cell data")
    v = re.search(r"volume sum ([0-9.e+-]+) min ([0-9.e+-]+)", text)
    check(v and float(v.group(2)) > 0, f"every cell has a positive volume ({nprisms} prisms among them)")
    check(v and abs(float(v.group(1)) - 3.0) < 1e-9, "volumes sum to the channel's 3.0")

print(f"{sum(results)} passed, {len(results) - sum(results)} failed")
sys.exit(0 if all(results) else 1)
