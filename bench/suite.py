#!/usr/bin/python3
"""The benchmark suite of bench/README.md: inputs, runs, one report.

  suite.py inputs                 generate (or reuse) the inputs in build/bench/inputs
  suite.py run quick|full [opts]  run snappy and immerse, print the tables

bench/make_inputs.sh and bench/run_suite.sh call this; every figure is
measured from outside (/usr/bin/time: wall, user+sys, peak RSS) and the cell
counts and stage times are read from each tool's own log.
"""
import argparse
import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
WORK = os.path.join(ROOT, "build", "bench")
INPUTS = os.path.join(WORK, "inputs")
FOAM_ENV = dict(os.environ, WM_PROJECT_DIR="/usr/share/openfoam")

# The case (bench/README.md): [-10,10]^2 x [0,1] in 160 x 160 x 8 hexahedra of
# 0.125; the cylinder (diameter 1, axis z, caps outside the span); a box over
# the cylinder and its near wake, through the span, at level 2.
DOMAIN = "-10,-10,0,10,10,1"
CELLS = "160,160,8"
BOX = "-1.5,-1.5,-1,6,1.5,2"
BOX_LEVEL = 2
LOCATION = "-7.0321 6.1137 0.4373"  # snappy's locationInMesh: outside the body, on no face

MODES = {
    # level: the compared case; series: levels of the scaling series;
    # remesh/mask: levels of those figures (level 4 is about 1.1 million cells).
    # The series has no box, so that it starts at 0.39 million cells (level 4)
    # and grows about 3.5x a level: 0.94, 3.1, 11, about 45 million at level 8.
    "quick": dict(level=4, series=[4, 5, 6], remesh=4, mask=3, micro_time=0.1, full_distance=False),
    "full": dict(level=6, series=[4, 5, 6, 7, 8], remesh=4, mask=4, micro_time=0.5, full_distance=True),
}


def log(msg):
    print(msg, file=sys.stderr, flush=True)


# ---------------------------------------------------------------- inputs

def cached(out, recipe, make):
    """Runs make() unless `out` exists and was made by the same recipe."""
    stamp = out + ".recipe"
    key = hashlib.sha1(recipe.encode()).hexdigest()
    if os.path.exists(out) and os.path.exists(stamp) and open(stamp).read() == key:
        return out
    log(f"making {os.path.relpath(out, ROOT)}")
    if os.path.isdir(out):
        shutil.rmtree(out)
    make()
    with open(stamp, "w") as f:
        f.write(key)
    return out


def file_key(path):
    return hashlib.sha1(open(path, "rb").read()).hexdigest()


def make_inputs(immerse):
    os.makedirs(INPUTS, exist_ok=True)
    py = "/usr/bin/python3"
    gen = os.path.join(ROOT, "scripts", "make_cylinder_z_stl.py")
    stls = {
        # The paper's cylinder: 440,856 triangles of about 5e-3.
        "cylinder.stl": ["--segments", "628", "--rings", "350"],
        # The mask figure's body: 1,002,000 triangles.
        "cylinder_1m.stl": ["--segments", "1000", "--rings", "500"],
    }
    paths = {}
    for name, args in stls.items():
        out = os.path.join(INPUTS, name)
        cmd = [py, gen, out] + args
        cached(out, file_key(gen) + " ".join(args), lambda: run_checked(cmd))
        paths[name] = out
    # The hybrid background, meshed once by immerse from the .geo (Gmsh), so
    # that the timed runs read a .msh rather than mesh on the fly.
    geo = os.path.join(ROOT, "bench", "inputs", "hybrid_bg.geo")
    msh = os.path.join(INPUTS, "hybrid_bg.msh")
    cached(msh, file_key(geo), lambda: run_checked([immerse, "refine", "-q", "--mesh", geo, "-o", msh]))
    paths["hybrid_bg.msh"] = msh
    # The hexahedral background as a polyMesh for snappy: immerse writes the
    # same box, unrefined, when given no body.
    poly = os.path.join(INPUTS, "hex_bg", "constant", "polyMesh")

    def write_poly():
        os.makedirs(os.path.dirname(poly), exist_ok=True)
        run_checked([immerse, "refine", "-q", "--cartesian", DOMAIN, "--cells", CELLS, "-o", poly])
    cached(poly, DOMAIN + CELLS, write_poly)
    paths["hex_bg"] = poly
    return paths


def run_checked(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        sys.exit(f"failed: {' '.join(cmd)}\n{p.stdout}{p.stderr}")


# ---------------------------------------------------------------- measuring

def measure(name, cmd, logs, cwd=None, env=None, timeout=None):
    """Runs cmd under /usr/bin/time; returns dict(wall, cpu, rss, rc, log)."""
    logf, timef = os.path.join(logs, name + ".log"), os.path.join(logs, name + ".time")
    full = ["/usr/bin/time", "-o", timef, "-f", "%e %U %S %M"] + cmd
    if timeout:
        full = ["timeout", str(timeout)] + full
    log(f"  {name}: {' '.join(cmd)}")
    with open(logf, "w") as f:
        rc = subprocess.run(full, stdout=f, stderr=subprocess.STDOUT, cwd=cwd, env=env).returncode
    r = dict(name=name, rc=rc, log=open(logf).read(), cmd=" ".join(cmd))
    try:
        last = open(timef).read().strip().splitlines()[-1].split()
        r.update(wall=float(last[0]), cpu=float(last[1]) + float(last[2]), rss=int(last[3]) * 1024)
    except (OSError, IndexError, ValueError):
        r.update(wall=float("nan"), cpu=float("nan"), rss=0)
    if rc == 124:
        r["note"] = f"timed out after {timeout} s"
    elif rc != 0:
        r["note"] = f"exit {rc}"
    return r


def num(pattern, text, cast=float, last=False):
    m = re.findall(pattern, text)
    return cast(m[-1] if last else m[0]) if m else None


def parse_immerse(r):
    t = r["log"]
    r["cells_in"] = num(r"input cells (\d+) ->", t, int)
    r["cells_out"] = num(r"-> output cells (\d+)", t, int)
    stages = dict((k.strip(), float(v)) for k, v in re.findall(r"^  ([a-z][a-z ]+?)\s+([\d.]+) s$", t, re.M))
    r["stages"] = stages
    r["write"] = stages.get("write", 0.0)
    r["mask"] = re.findall(r"^mask: .*$", t, re.M)
    r["levels"] = {int(l): int(n) for l, n in re.findall(r"^\s+(\d+)(?:\s+\d+){4}\s+(\d+)$", t, re.M)}
    r["winding_qps"] = num(r"winding queries \([\d.]+ s, (\d+) queries/s\)", t)
    r["distance_pps"] = num(r"distance [\d.]+ s \((\d+) points/s\)", t)
    return r


def parse_snappy(r):
    t = r["log"]
    r["cells_in"] = num(r"Initial mesh : cells:(\d+)", t, int)
    # snappy removes the cells beyond the surface (inside the cylinder) when
    # it selects the region of locationInMesh: "Selected for keeping : K"
    # after a mesh of N cells removes N - K; v1912 does it twice.
    removed, current = 0, None
    for m in re.finditer(r"cells:(\d+)|Selected for keeping : (\d+) cells", t):
        if m.group(1):
            current = int(m.group(1))
        elif current is not None:
            removed += max(0, current - int(m.group(2)))
            current = int(m.group(2))
    r["removed"] = removed
    r["cells_out"] = num(r"Refined mesh : cells:(\d+)", t, int, last=True)
    r["write"] = num(r"Wrote mesh in = ([\d.]+) s", t, float, last=True) or 0.0
    blocks = re.findall(r"Cells per refinement level:\n((?:\s+\d+\s+\d+\n)+)", t)
    r["levels"] = {int(l): int(n) for l, n in re.findall(r"(\d+)\s+(\d+)", blocks[-1])} if blocks else {}
    r["snappy_says"] = num(r"Finished meshing in = ([\d.]+) s", t)
    return r


def immerse_case(immerse, stl, level, out, background=None, extra=(), threads=0, box=True):
    bg = ["--mesh", background] if background else ["--cartesian", DOMAIN, "--cells", CELLS]
    cmd = [immerse, "refine"] + bg + ["--stl", stl, "--level", str(level), "-o", out] + list(extra)
    if box:
        cmd += ["--box", BOX, "--box-level", str(BOX_LEVEL)]
    if threads:
        cmd += ["--threads", str(threads)]
    return cmd


def snappy_case(paths, level, logs):
    """A fresh case directory: system/ from bench/snappy, the background polyMesh, the STL."""
    case = os.path.join(logs, f"snappy_l{level}")
    shutil.rmtree(case, ignore_errors=True)
    src = os.path.join(ROOT, "bench", "snappy", "system")
    os.makedirs(os.path.join(case, "system"))
    for f in ("controlDict", "fvSchemes", "fvSolution"):
        shutil.copy(os.path.join(src, f), os.path.join(case, "system", f))
    lo, hi = BOX.split(",")[:3], BOX.split(",")[3:]
    d = open(os.path.join(src, "snappyHexMeshDict.in")).read()
    for k, v in dict(LEVEL=str(level), BOX_MIN=" ".join(lo), BOX_MAX=" ".join(hi),
                     BOX_LEVEL=str(BOX_LEVEL), LOCATION=LOCATION).items():
        d = d.replace(f"@{k}@", v)
    open(os.path.join(case, "system", "snappyHexMeshDict"), "w").write(d)
    shutil.copytree(paths["hex_bg"], os.path.join(case, "constant", "polyMesh"))
    os.makedirs(os.path.join(case, "constant", "triSurface"))
    os.symlink(paths["cylinder.stl"], os.path.join(case, "constant", "triSurface", "body.stl"))
    return case


def remove(path):
    if os.path.isdir(path):
        shutil.rmtree(path, ignore_errors=True)
    elif os.path.exists(path):
        os.remove(path)


# ---------------------------------------------------------------- report

def fmt(v, spec):
    if v is None or v != v:
        return "-"
    return format(v, spec)


def row_figures(r):
    out = r.get("cells_out") or 0
    busy = r["wall"] - (r.get("write") or 0)
    return dict(
        cells_in=r.get("cells_in"), cells_out=out, wall=r["wall"], cpu=r["cpu"], busy=busy,
        rss=r["rss"] / 2**20, rate=out / busy / 1e6 if out and busy > 0 else None,
        bpc=r["rss"] / out if out else None)


def print_head(title, columns):
    """A table's title, its header (name, width; the first left-aligned) and a rule."""
    head = " ".join(f"{n:{w}}" if i == 0 else f"{n:>{w}}" for i, (n, w) in enumerate(columns))
    print(f"\n== {title}\n{head}\n" + "-" * len(head))


def print_compare(rows, snappy):
    print_head("paper-scale cylinder case (ratio measured in this run)",
               [("case / tool", 52), ("cells in", 9), ("cells out", 10), ("wall s", 8), ("CPU s", 8),
                ("-write s", 8), ("peak MiB", 9), ("Mcell/s", 8), ("B/cell", 7), ("snappy/x", 9)])
    for label, r in rows:
        f = row_figures(r)
        ratio = snappy["wall"] / r["wall"] if snappy and r is not snappy and r["wall"] > 0 else None
        print(f"{label:52} {fmt(f['cells_in'], 'd'):>9} {fmt(f['cells_out'], 'd'):>10} "
              f"{fmt(f['wall'], '.2f'):>8} {fmt(f['cpu'], '.2f'):>8} {fmt(f['busy'], '.2f'):>8} "
              f"{fmt(f['rss'], '.0f'):>9} {fmt(f['rate'], '.2f'):>8} {fmt(f['bpc'], '.0f'):>7} "
              f"{fmt(ratio, '.1f'):>9}" + (f"  [{r['note']}]" if r.get("note") else ""))
    if snappy:
        print(f"snappy keeps {snappy.get('cells_out')} cells outside the body and removed {snappy.get('removed')} "
              f"beyond its surface (its own 'Finished meshing in': {snappy.get('snappy_says')} s).")
        imm = rows[1][1] if len(rows) > 1 else {}
        inside = [num(r"mask: (\d+) cells inside", m, int) for _, r in rows for m in r.get("mask", [])[:1]]
        if inside and imm.get("cells_out"):
            print(f"immerse keeps all {imm['cells_out']} cells and labels {inside[0]} inside the body: "
                  f"{imm['cells_out'] - inside[0]} outside, the counterpart of snappy's kept cells.")
        for who, r in (("snappy", snappy), ("immerse", imm)):
            lv = r.get("levels") or {}
            if lv:
                top = max(lv)
                print(f"finest level {who}: {top} ({lv[top]} cells), cells per level {dict(sorted(lv.items()))}")
    print("-write s: wall minus the tool's own write time; Mcell/s = cells out / that; "
          "B/cell = peak RSS / cells out; snappy/x = snappy wall / this wall.")


def print_series(series, cap_note):
    import numpy as np
    print_head("scaling series: immerse alone, hexahedral case without the box, refinement only (--no-mask)",
               [("level", 5), ("cells out", 11), ("wall s", 8), ("-write s", 8), ("refine s", 8),
                ("peak MiB", 9), ("Mcell/s", 8), ("B/cell", 7), ("ns/cell", 8)])
    xs, ys = [], []
    for lev, r in series:
        f = row_figures(r)
        ok = r["rc"] == 0 and f["cells_out"]
        if ok:
            xs.append(f["cells_out"])
            ys.append(f["busy"])
        print(f"{lev:>5} {fmt(f['cells_out'], 'd'):>11} {fmt(f['wall'], '.2f'):>8} {fmt(f['busy'], '.2f'):>8} "
              f"{fmt(r.get('stages', {}).get('refine'), '.2f'):>8} {fmt(f['rss'], '.0f'):>9} "
              f"{fmt(f['rate'], '.2f'):>8} {fmt(f['bpc'], '.0f'):>7} "
              f"{fmt(f['busy'] / f['cells_out'] * 1e9 if ok else None, '.0f'):>8}"
              + (f"  [{r['note']}]" if r.get("note") else ""))
    if cap_note:
        print(cap_note)
    if len(xs) >= 3:
        x, y = np.array(xs, float), np.array(ys, float)
        b, a = np.polyfit(x, y, 1)
        res = y - (a + b * x)
        r2 = 1 - (res @ res) / ((y - y.mean()) @ (y - y.mean())) if len(x) > 2 else 1.0
        p = np.polyfit(np.log(x), np.log(y), 1)[0]
        print(f"least squares, time without write = {a:.3f} s + {b * 1e9:.1f} ns x cells (R^2 {r2:.4f}); "
              f"log-log slope {p:.3f} (1 = linear)")


def print_figure(title, r, extra=""):
    f = row_figures(r)
    s = r.get("stages", {})
    parts = ", ".join(f"{k} {v:.3f}" for k, v in s.items() if k != "total")
    print(f"\n== {title}\n{f['cells_out']} cells: wall {f['wall']:.2f} s, CPU {f['cpu']:.2f} s, "
          f"peak {f['rss']:.0f} MiB" + (f"  [{r['note']}]" if r.get("note") else ""))
    print(f"stages (s): {parts}")
    if extra:
        print(extra)


def print_micro(results):
    print("\n== micro-benchmarks (Google Benchmark; rates are per run, 2 threads = both cores together)")
    for b in results:
        if b.get("run_type") == "aggregate":
            continue
        if "positions/s" in b:  # the session's re-mesh: seconds a position, and the steps
            steps = ", ".join(f"{k[:-2]} {b[k]:.3f}" for k in ("copy_s", "index_s", "refine_s", "mask_s", "write_s") if k in b)
            print(f"  {b['name']:56} {b['real_time'] / 1000:14.3f} s a position ({steps} s; {b['cells']:,.0f} cells)")
            continue
        if "bytes_per_second" in b:  # the host's price of fresh pages
            print(f"  {b['name']:56} {b['bytes_per_second'] / 1e9:14.2f} GB/s")
            continue
        rate = b.get("children/s") or b.get("items_per_second")
        unit = "children/s" if "children/s" in b else "triangles/s" if b["name"].startswith(("BM_is_closed", "BM_index_build")) else "queries/s"
        print(f"  {b['name']:56} {rate:14,.0f} {unit}")


# ---------------------------------------------------------------- the run


class Runner:
    """What every part needs: the binary, the inputs, where logs and outputs go."""

    def __init__(self, args):
        self.args, self.mode = args, MODES[args.mode]
        self.immerse = os.path.abspath(args.immerse)
        self.paths = make_inputs(self.immerse)
        self.logs = os.path.join(WORK, "logs", args.mode)
        os.makedirs(self.logs, exist_ok=True)  # each run overwrites its own files only
        self.disk = os.path.join(WORK, "out")
        os.makedirs(self.disk, exist_ok=True)
        self.shm = f"/dev/shm/immerse-bench-{os.getpid()}"
        os.makedirs(self.shm, exist_ok=True)
        self.nice = ["nice", "-n", str(args.nice)] if args.nice else []
        self.level = args.level or self.mode["level"]

    def immerse_run(self, name, level, out, background=None, extra=(), stl=None, box=True, timeout=None):
        """One immerse run, its output removed afterwards (only the log is kept)."""
        cmd = immerse_case(self.immerse, stl or self.paths["cylinder.stl"], level, out, background, extra,
                           self.args.threads, box)
        r = parse_immerse(measure(name, self.nice + cmd, self.logs, timeout=timeout or self.args.immerse_timeout))
        remove(out)
        return r


def part_compare(R):
    log(f"paper-scale case, level {R.level}")
    rows, snappy = [], None
    if not R.args.no_snappy:
        case = snappy_case(R.paths, R.level, R.logs)
        snappy = parse_snappy(measure("snappy", R.nice + ["snappyHexMesh", "-overwrite"], R.logs, cwd=case,
                                      env=FOAM_ENV, timeout=R.args.snappy_timeout))
        remove(os.path.join(case, "constant", "polyMesh"))
        rows.append(("hex  snappyHexMesh castellation (1 core)", snappy))
    hyb = R.paths["hybrid_bg.msh"]
    variants = [  # label, log name, background (None: the box), flags, output
        ("refine, write .h5 to disk", "hex_refine", None, ["--no-mask"], R.disk),
        ("refine, write .h5 to tmpfs", "hex_refine_shm", None, ["--no-mask"], R.shm),
        ("refine, write polyMesh to disk", "hex_refine_poly", None, ["--no-mask"], "polyMesh"),
        ("refine + mask, no distance", "hex_mask", None, ["--no-distance"], R.disk),
        ("refine + mask + distance (cutoff 0.1)", "hex_cutoff", None, ["--distance-cutoff", "0.1"], R.disk),
    ]
    if R.mode["full_distance"] and not R.args.no_full_distance:
        variants.append(("refine + mask + unbounded distance", "hex_full", None, [], R.disk))
    variants += [
        ("refine, write .h5 to disk", "hyb_refine", hyb, ["--no-mask"], R.disk),
        ("refine + mask + distance (cutoff 0.1)", "hyb_cutoff", hyb, ["--distance-cutoff", "0.1"], R.disk),
    ]
    for label, name, bg, extra, where in variants:
        # The unbounded distance is very slow near the cylinder's axis
        # (README): give it 10 minutes, then report the timeout.
        limit = min(600, R.args.immerse_timeout) if name == "hex_full" else None
        if where == "polyMesh":
            case = os.path.join(R.disk, name)
            remove(case)
            os.makedirs(os.path.join(case, "constant"))
            r = R.immerse_run(name, R.level, os.path.join(case, "constant", "polyMesh"), bg, extra, timeout=limit)
            remove(case)
        else:
            r = R.immerse_run(name, R.level, os.path.join(where, name + ".h5"), bg, extra, timeout=limit)
        rows.append((("hyb  " if bg else "hex  ") + "immerse " + label, r))
    return rows, snappy


def part_series(R):
    log("scaling series")
    series, cap_note = [], ""
    for lev in (R.args.series or R.mode["series"]):
        # Predict the next peak from the last bytes/cell and the last growth in cells.
        if len(series) >= 2 and all(r["rc"] == 0 for _, r in series[-2:]):
            (_, p), (_, q) = series[-2:]
            grow = q["cells_out"] / p["cells_out"]
            guess = q["rss"] * grow / 2**30
            if guess > R.args.max_gib:
                cap_note = (f"level {lev} not run: predicted peak {guess:.1f} GiB "
                            f"(x{grow:.1f} cells) exceeds --max-gib {R.args.max_gib}")
                break
        r = R.immerse_run(f"series_l{lev}", lev, os.path.join(R.disk, f"series_l{lev}.h5"), None, ["--no-mask"],
                          box=False)
        series.append((lev, r))
        if r["rc"] != 0:
            cap_note = f"level {lev} failed ({r.get('note')}): series stopped"
            break
    return series, cap_note


# The re-mesh command at one unmoved position, then at REMESH_MOVES new
# ones, as an optimizer's steps (the session benchmark's shifts): one run
# of a second's command moves with the host by a third (bench/README.md).
REMESH_MOVES = 5


def part_remesh(R):
    """The runs as the optimizer's loop makes them: by default (each output
    flushed to the disk before its rename) and with --no-sync (output.sync =
    false: a scratch mesh), alternated at each moved position so that both
    see the same spells of the host."""
    log("re-mesh for a new body position")
    shifts = ["0,0,0"] + [f"{0.0123 + 1e-3 * k:.4f},0.0071,0" for k in range(REMESH_MOVES)]

    def run(tag, flags, k):
        return R.immerse_run(f"remesh{tag}{k}", R.mode["remesh"], os.path.join(R.disk, f"remesh{tag}{k}.h5"), None,
                             ["--translate", shifts[k], "--distance-cutoff", "0.1"] + flags)
    durable, nosync = [run("", [], 0)], []
    for k in range(1, len(shifts)):
        durable.append(run("", [], k))
        nosync.append(run("_nosync", ["--no-sync"], k))
    return durable, nosync


def part_mask(R):
    log("mask and distance against a 1-million-triangle body")
    return [R.immerse_run(name, R.mode["mask"], os.path.join(R.shm, name + ".h5"), None, extra,
                          stl=R.paths["cylinder_1m.stl"])
            for name, extra in [("mask_cutoff", ["--distance-cutoff", "0.1"]), ("mask_only", ["--no-distance"])]]


def part_micro(R):
    micro = []
    bdir = os.path.join(ROOT, R.args.bench_build, "bench")
    for b in ("immerse_bench_split", "immerse_bench_queries", "immerse_bench_remesh", "immerse_bench_memory"):
        exe = os.path.join(bdir, b)
        if not os.path.exists(exe):
            log(f"  {b}: not built (cmake -DIMMERSE_BENCH=ON into {R.args.bench_build}), skipped")
            continue
        js = os.path.join(R.logs, b + ".json")
        measure(b, R.nice + [exe, f"--benchmark_min_time={R.mode['micro_time']}",
                             f"--benchmark_out={js}", "--benchmark_out_format=json"], R.logs)
        if os.path.exists(js):
            micro += json.load(open(js))["benchmarks"]
    return micro


def host_probe(R, when):
    """GB/s at which fresh 2 MiB pages are first touched (both cores), or None.

    On the virtual machines measured the host backs a guest page only when it
    is first written and takes freed ones back, so this rate moves by 30x
    from minute to minute, and with it every figure that allocates
    (bench/micro/memory.cpp). Taken before and after the runs, it says which
    state of the host the figures between were measured in."""
    exe = os.path.join(ROOT, R.args.bench_build, "bench", "immerse_bench_memory")
    if not os.path.exists(exe):
        return None
    js = os.path.join(R.logs, f"host_probe_{when}.json")
    measure(f"host_probe_{when}", [exe, "--benchmark_filter=BM_first_touch/huge:1/.*threads:2",
                                   f"--benchmark_out={js}", "--benchmark_out_format=json"], R.logs)
    try:
        return json.load(open(js))["benchmarks"][0]["bytes_per_second"] / 1e9
    except (OSError, ValueError, KeyError, IndexError):
        return None


PARTS = dict(compare=part_compare, series=part_series, remesh=part_remesh, mask=part_mask, micro=part_micro)


def run(args):
    bad = set(args.parts.split(",")) - set(PARTS)
    if bad:
        sys.exit(f"unknown part(s) {','.join(sorted(bad))}: choose from {','.join(PARTS)}")
    R = Runner(args)
    res = {}
    try:
        probe = [host_probe(R, "before")]
        for p in args.parts.split(","):
            res[p] = PARTS[p](R)
        probe.append(host_probe(R, "after"))
    finally:
        shutil.rmtree(R.shm, ignore_errors=True)

    print(f"\nimmerse benchmark suite, mode {args.mode}, {time.strftime('%Y-%m-%d %H:%M')}, "
          f"{os.cpu_count()} cores, load average {os.getloadavg()[0]:.1f}, {R.immerse}")
    print(f"case: --cartesian {DOMAIN} --cells {CELLS} (hybrid: bench/inputs/hybrid_bg.geo), "
          f"cylinder D=1 of 440,856 triangles, level {R.level}, box {BOX} level {BOX_LEVEL}")
    if all(v is not None for v in probe):
        print(f"host: fresh 2 MiB pages first touched at {probe[0]:.2f} GB/s before the runs, {probe[1]:.2f} GB/s "
              "after (both cores; pages already backed are rewritten at about 30 GB/s a core): "
              "below about 2 GB/s, every figure that allocates is slowed (bench/README.md, immerse_bench_memory)")
    if "compare" in res:
        print_compare(*res["compare"])
    if "series" in res:
        print_series(*res["series"])
    if "remesh" in res:
        # remesh0 unmoved; remesh1 ... at k = 0 ...; then remesh_nosync1 ... at the same k.
        durable, nosync = res["remesh"]
        first = durable[0]
        unmoved = f"first run (unmoved, remesh0): wall {first['wall']:.2f} s" if first["rc"] == 0 else \
            f"first run (unmoved, remesh0): {first.get('note')}"
        for tag, how, moved, extra in [("", "each output flushed to the disk before its rename (the default)",
                                        durable[1:], f"; {unmoved}"),
                                       ("_nosync", "with --no-sync (output.sync = false)", nosync, "")]:
            ok = sorted((r for r in moved if r["rc"] == 0 and math.isfinite(r.get("wall", math.nan))),
                        key=lambda r: r["wall"])
            walls = ", ".join(f"{r['wall']:.2f}" if r in ok else f"{r['name']}: {r.get('note') or 'no time'}"
                              for r in moved)
            title = (f"re-mesh: level-{R.mode['remesh']} case again with the body moved by (0.0123 + 0.001 k, 0.0071, 0), "
                     f"k = 0 ... {len(moved) - 1} (remesh{tag}1 ... remesh{tag}{len(moved)}), mask and distance "
                     f"(cutoff 0.1) included, {how}")
            if ok:
                median = ok[(len(ok) - 1) // 2]
                print_figure(f"{title}: the median run ({median['name']})", median,
                             f"moved runs' wall: {walls} s (median {median['wall']:.2f} s){extra}")
            else:
                print(f"\n== {title}\nno moved run succeeded: {walls}{extra}")
    for r in res.get("mask", []):
        print_figure(f"mask: {r['name']}, level-{R.mode['mask']} case, 1,002,000-triangle cylinder", r,
                     "\n".join(r["mask"]))
    if res.get("micro"):
        print_micro(res["micro"])
    print(f"\nlogs: {os.path.relpath(R.logs, ROOT)}")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = ap.add_subparsers(dest="what", required=True)
    pi = sub.add_parser("inputs")
    pi.add_argument("--immerse", default=os.path.join(ROOT, "build", "immerse"))
    pr = sub.add_parser("run")
    pr.add_argument("mode", choices=MODES, nargs="?", default="quick")
    pr.add_argument("--immerse", default=os.path.join(ROOT, "build", "immerse"), help="binary to measure")
    pr.add_argument("--bench-build", default="build-bench", help="build tree with -DIMMERSE_BENCH=ON")
    pr.add_argument("--level", type=int, help="level of the compared case (default: by mode)")
    pr.add_argument("--series", type=lambda s: [int(v) for v in s.split(",")], help="levels, e.g. 4,5,6")
    pr.add_argument("--no-snappy", action="store_true")
    pr.add_argument("--no-full-distance", action="store_true", help="skip the unbounded distance row (full)")
    # The small cases before the series: the series' largest leaves the host
    # slow to back fresh pages for minutes (bench/README.md).
    pr.add_argument("--parts", default="compare,remesh,mask,series,micro", help="figures to make, comma-separated, any of compare,remesh,mask,series,micro")
    pr.add_argument("--threads", type=int, default=0, help="immerse --threads (default: all cores)")
    pr.add_argument("--max-gib", type=float, default=20, help="skip series sizes predicted above this peak")
    pr.add_argument("--nice", type=int, default=0, help="run every tool under nice -n N")
    pr.add_argument("--snappy-timeout", type=int, default=7200)
    pr.add_argument("--immerse-timeout", type=int, default=1800)
    a = ap.parse_args()
    if a.what == "inputs":
        for k, v in make_inputs(os.path.abspath(a.immerse)).items():
            print(f"{k:16} {os.path.relpath(v, ROOT)}")
    else:
        run(a)


if __name__ == "__main__":
    main()
