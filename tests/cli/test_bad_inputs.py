#!/usr/bin/env python3
"""Every bad input gives a one-line error naming the file and the problem,
a non-zero exit, and no file at the output path (nor a temporary beside it).

Usage: test_bad_inputs.py IMMERSE BAD_DIR
"""
import os
import subprocess
import sys
import tempfile

immerse, bad = sys.argv[1], sys.argv[2]
demo = os.path.normpath(os.path.join(bad, "..", "..", "examples", "hybrid"))
geo = os.path.join(demo, "hybrid.geo")
stl = os.path.join(demo, "sphere.stl")


def b(name):
    return os.path.join(bad, name)


# (arguments before -o, file the message must name, phrase it must contain, exit code)
CASES = [
    (["--mesh", b("missing.msh")], "missing.msh", "cannot open", 1),
    (["--mesh", b("empty.msh")], "empty.msh", "", 1),
    (["--mesh", b("garbage.msh")], "garbage.msh", "", 1),
    (["--mesh", b("inverted_tet.msh")], "inverted_tet.msh", "element 2 (TETRA4) is inverted", 1),
    (["--mesh", b("second_order_tet.msh")], "second_order_tet.msh", "unsupported Tetrahedron 10", 1),
    (["--mesh", b("second_order_boundary.msh")], "second_order_boundary.msh", "boundary element 2: unsupported", 1),
    (["--mesh", b("not_a_face.msh")], "not_a_face.msh", "boundary element 42 (TRI3) is not a boundary face", 1),
    (["--mesh", b("hanging_nodes.msh")], "hanging_nodes.msh", "not conforming", 1),
    (["--mesh", b("unglued_blocks.msh")], "unglued_blocks.msh", "not conforming", 1),
    (["--mesh", b("degenerate_tet.msh")], "degenerate_tet.msh", "inverted or flat", 1),
    (["--mesh", b("nan_node.msh")], "nan_node.msh", "non-finite node coordinate", 1),
    (["--mesh", b("surface_only.msh")], "surface_only.msh", "no volume elements", 1),
    (["--mesh", geo, "--stl", b("ascii_no_facets.stl"), "--level", "2"], "ascii_no_facets.stl", "no triangles", 1),
    (["--mesh", geo, "--stl", b("binary_count_lying_low.stl"), "--level", "2"], "binary_count_lying_low.stl", "does not match the 1 triangles", 1),
    ([b("config_duplicate_key.toml")], "config_duplicate_key.toml", "cannot redefine", 1),
    (["--mesh", geo, "--stl", b("empty.stl"), "--level", "2"], "empty.stl", "empty file", 1),
    (["--mesh", geo, "--stl", b("missing.stl"), "--level", "2"], "missing.stl", "cannot open", 1),
    (["--mesh", geo, "--stl", os.path.dirname(b("missing.stl")), "--level", "2"], "bad", "is a directory", 1),
    (["--mesh", geo, "--stl", b("ascii_no_endsolid.stl"), "--level", "2"], "ascii_no_endsolid.stl", "truncated", 1),
    (["--mesh", geo, "--stl", b("ascii_bad_number.stl"), "--level", "2"], "ascii_bad_number.stl", "line 5: bad coordinate 'zero'", 1),
    (["--mesh", geo, "--stl", b("ascii_nan.stl"), "--level", "2"], "ascii_nan.stl", "non-finite", 1),
    (["--mesh", geo, "--stl", b("binary_truncated.stl"), "--level", "2"], "binary_truncated.stl", "100 triangles", 1),
    (["--mesh", geo, "--stl", b("binary_solid_header_lying.stl"), "--level", "2"], "binary_solid_header_lying.stl", "corrupt binary STL", 1),
    (["--mesh", geo, "--stl", b("binary_infinite.stl"), "--level", "2"], "binary_infinite.stl", "triangle 2: non-finite", 1),
    ([b("config_unknown_key.toml")], "config_unknown_key.toml", "line 4: unknown key 'refinement.balanse'", 1),
    ([b("config_wrong_type.toml")], "config_wrong_type.toml", "'body.level' must be an integer", 1),
    ([b("config_level_range.toml")], "config_level_range.toml", "out of range", 1),
    ([b("config_box_inside_out.toml")], "config_box_inside_out.toml", "inside-out", 1),
    ([b("config_syntax.toml")], "config_syntax.toml", "line 1", 1),
    ([b("config_no_background.toml")], "config_no_background.toml", "no background mesh", 1),
    ([b("config_criterion.toml")], "config_criterion.toml", "criterion", 1),
    ([b("missing.toml")], "missing.toml", "cannot open", 1),
    ([b("config_band_distance.toml")], "config_band_distance.toml", "band's distance must be positive", 1),
    ([b("config_sweep_parameter.toml")], "config_sweep_parameter.toml", "unknown parameter 'twist'", 1),
    ([b("config_rotate_axis.toml")], "config_rotate_axis.toml", "axis' is zero", 1),
    ([b("config_scale_overflow.toml")], "sphere.stl", "placed coordinate is not finite", 1),
    ([b("config_memory_limit.toml")], "config_memory_limit.toml", "'refinement.memory_limit' must be a positive", 1),
    ([b("config_output_sync.toml")], "config_output_sync.toml", "line 5: 'output.sync' must be true or false", 1),
    ([b("config_huge_cartesian.toml")], "config_huge_cartesian.toml", "more than the memory limit", 1),
    (["--mesh", geo, "--stl", stl, "--level", "12", "--memory-limit", "0.25"], "", "more than the memory limit", 1),
    # 32-bit ids: a balanced partition holds at most 2^27-1 cells (checked before the box is built).
    (["--cartesian", "0,0,0,1,1,1", "--cells", "512,512,513", "--memory-limit", "100000"], "",
     "more than one partition holds (134217727)", 1),
    (["--mesh", geo, "--stl", stl, "--level", "2", "--rotate", "0,0,1,0,0,0"], "", "expected 7 comma-separated numbers", 1),
    (["--mesh", geo, "--stl", stl], "", "each --stl needs its own --level", 1),
    (["--mesh", geo, "--box", "0,0,0,1,1", "--box-level", "1"], "", "expected 6 comma-separated numbers", 1),
    (["--mesh", geo, "--box", "1,0,0,0,1,1", "--box-level", "1"], "", "inside-out", 1),
    (["--mesh", geo, "--stl", stl, "--level", "-1"], "", "out of range", 1),
    (["--cartesian", "0,0,0,1,1,1", "--cells", "0,1,1"], "", "positive integers", 1),
    (["--mesh", geo, "--cartesian", "0,0,0,1,1,1", "--cells", "1,1,1"], "", "either --mesh or --cartesian", 1),
    (["--mesh", geo, "--mesh", geo], "", "", 2),
    (["--mesh", geo, "--threads", "-2"], "", "", 2),
    (["--mesh", geo, "--bogus"], "", "", 2),
    (["--mesh", geo, "--stl", stl, "--level", "1", "--distance-cutoff", "0"], "", "", 2),
]

failures = []
with tempfile.TemporaryDirectory() as tmp:
    for args, name, phrase, code in CASES:
        out = os.path.join(tmp, "out.h5")
        cmd = [immerse, "refine", *args, "-o", out]
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
        lines = [l for l in p.stderr.splitlines() if l.strip()]
        problems = []
        if p.returncode != code:
            problems.append(f"exit {p.returncode}, expected {code}")
        if code == 1 and len(lines) != 1:
            problems.append(f"{len(lines)} lines on stderr")
        msg = lines[0] if lines else ""
        if name and name not in msg:
            problems.append(f"message does not name {name}")
        if phrase and phrase not in msg:
            problems.append(f"message lacks '{phrase}'")
        if os.listdir(tmp):
            problems.append(f"left files: {os.listdir(tmp)}")
            for f in os.listdir(tmp):
                os.remove(os.path.join(tmp, f))
        status = "ok  " if not problems else "FAIL"
        print(f"{status} {' '.join(os.path.basename(a) for a in args)}\n       -> {msg}")
        if problems:
            failures.append((cmd, problems, p.stderr))

    # Output problems: a missing directory, and a directory in the way.
    in_the_way = os.path.join(tmp, "dir.h5")
    os.mkdir(in_the_way)
    # A read-only directory: /proc refuses new files even to root, which
    # passes every permission check; a mode-555 folder for everyone else.
    read_only = os.path.join(tmp, "read-only")
    os.mkdir(read_only)
    os.chmod(read_only, 0o555)
    targets = [(os.path.join(tmp, "no", "such", "dir", "out.h5"), "directory does not exist"),
               (in_the_way, "is a directory"),
               ("/proc/immerse-out.h5", "cannot create a file in its directory"),
               ("/proc/constant/polyMesh", "cannot create a file in its directory")]
    if os.geteuid() != 0:
        targets.append((os.path.join(read_only, "out.h5"), "not writable"))
    for target, phrase in targets:
        p = subprocess.run([immerse, "refine", "--mesh", geo, "-o", target], capture_output=True, text=True)
        msg = p.stderr.strip()
        ok = p.returncode == 3 and phrase in msg and target in msg and len(msg.splitlines()) == 1
        print(f"{'ok  ' if ok else 'FAIL'} -o {target}\n       -> {msg}")
        if not ok:
            failures.append((target, [f"exit {p.returncode}"], p.stderr))

    os.rmdir(in_the_way)
    os.rmdir(read_only)

    # An existing output stays intact when a later run fails.
    good = os.path.join(tmp, "good.h5")
    subprocess.run([immerse, "refine", "--mesh", geo, "-o", good, "-q"], check=True)
    before = open(good, "rb").read()
    p = subprocess.run([immerse, "refine", "--mesh", b("inverted_tet.msh"), "-o", good], capture_output=True)
    after = open(good, "rb").read()
    ok = p.returncode == 1 and before == after and sorted(os.listdir(tmp)) == ["good.h5"]
    print(f"{'ok  ' if ok else 'FAIL'} failed run leaves the previous output intact")
    if not ok:
        failures.append(("previous output", ["changed or extra files"], ""))

for cmd, problems, err in failures:
    print("FAILED:", cmd, problems, err, sep="\n  ")
n = len(CASES) + len(targets) + 1
print(f"{n - len(failures)} passed, {len(failures)} failed")
sys.exit(1 if failures else 0)
