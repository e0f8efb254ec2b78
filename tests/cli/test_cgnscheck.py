#!/usr/bin/env python3
"""The CGNS output checked by an independent tool: Debian's cgnscheck (from
cgns-convert) must report no error on the demo case. Warnings are printed,
not failures.

Usage: test_cgnscheck.py IMMERSE EXAMPLE_DIR
"""
import os
import subprocess
import sys
import tempfile
from collections import Counter

immerse, example = sys.argv[1], sys.argv[2]
CGNSCHECK = "/usr/bin/cgnscheck"
results = []


def check(cond, what):
    results.append(bool(cond))
    print(("ok   " if cond else "FAIL ") + what)


with tempfile.TemporaryDirectory() as tmp:
    out = os.path.join(tmp, "demo.cgns")
    p = subprocess.run([immerse, "refine", os.path.join(example, "case.toml"), "-o", out, "-q"],
                       capture_output=True, text=True, timeout=600)
    if p.returncode != 0:
        print(p.stdout, p.stderr)
    check(p.returncode == 0 and os.path.isfile(out), "immerse writes the demo as CGNS")
    check(not [f for f in os.listdir(tmp) if f != "demo.cgns"], "no temporary left beside the output")

    if os.path.isfile(out):
        c = subprocess.run([CGNSCHECK, out], capture_output=True, text=True, timeout=300)
        report = c.stdout + c.stderr
        print(report.rstrip())
        warnings = Counter(l.strip() for l in report.splitlines() if l.lstrip().startswith("WARNING"))
        for w, n in sorted(warnings.items()):
            print(f"cgnscheck warning (x{n}): {w}")
        check(c.returncode == 0, f"cgnscheck exits 0 (got {c.returncode})")
        check("error" not in report.lower(), "cgnscheck reports no error")
        # A check that read nothing would also be silent: it must have seen the zone.
        check(all(s in report for s in ('checking zone "Zone"', 'checking BC "walls"',
                                        'checking user data "ImmerseInterfaces"', "checking complete")),
              "cgnscheck went through the zone, its BCs and the interface tables")

print(f"{sum(results)} passed, {len(results) - sum(results)} failed")
sys.exit(0 if all(results) else 1)
