#!/usr/bin/env python3
"""A run killed with SIGKILL at any moment leaves no file at the output path
(or the previous one, byte for byte), never a half-written file under the
final name; the hidden temporary it may leave (".NAME.tmp-PID") is removed
by the next run, and a running process's temporary never is.

Native .h5, FSDM, CGNS, MSH and an OpenFOAM polyMesh directory, each with
and without a previous output: 2 x IMMERSE_SIGKILL_TRIALS kills (default 5),
half at a random moment of the whole run, half at a random moment after the
temporary appears (the directory is polled).

Usage: test_sigkill.py IMMERSE [unused]
"""
import os
import random
import shutil
import signal
import subprocess
import sys
import tempfile
import time

import h5py
import numpy as np

immerse = sys.argv[1]
TRIALS = int(os.environ.get("IMMERSE_SIGKILL_TRIALS", "5"))
# Half a second of refinement, 0.02-0.3 s of writing (40k cells).
CASE = ["--cartesian", "0,0,0,1,1,1", "--cells", "24,24,24",
        "--box", "0.3,0.3,0.3,0.6,0.6,0.6", "--box-level", "2", "--no-mask", "-q", "--threads", "1"]
OLD = ["--cartesian", "0,0,0,1,1,1", "--cells", "6,6,6", "--no-mask", "-q"]  # the "previous" output
OUTPUTS = ["a.h5", "a.fsdm.h5", "a.cgns", "a.msh", "case/constant/polyMesh"]
rng = random.Random(int(os.environ.get("IMMERSE_SIGKILL_SEED", "1")))
results = []


def check(cond, what):
    results.append(bool(cond))
    print(("ok   " if cond else "FAIL ") + what, flush=True)


def snapshot(path):
    """Bytes of a file, or {name: bytes} of a directory, or None."""
    if os.path.isdir(path):
        return {n: open(os.path.join(path, n), "rb").read() for n in sorted(os.listdir(path))}
    if os.path.isfile(path):
        return open(path, "rb").read()
    return None


def h5_content(path):
    """Every dataset and attribute: HDF5 files differ in timestamps only."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()]
            for k, a in obj.attrs.items():
                out[name + "@" + k] = a
        f.visititems(visit)
        for k, a in f.attrs.items():
            out["@" + k] = a
    return out


def same_content(path, ref):
    """Is the output at `path` a complete copy of the reference output `ref`?"""
    if path.endswith("polyMesh") or not path.endswith((".h5", ".cgns")):
        return snapshot(path) == snapshot(ref)
    try:
        a, b = h5_content(path), h5_content(ref)
    except OSError:
        return False  # not a readable HDF5 file
    return a.keys() == b.keys() and all(np.array_equal(np.asarray(a[k]), np.asarray(b[k])) for k in a)


def temporaries(path):
    d, name = os.path.split(path)
    if not os.path.isdir(d):
        return []
    return [n for n in os.listdir(d) if n.startswith("." + name + ".tmp-")]


def visible(path):
    """Entries of the output's folder other than hidden temporaries."""
    d = os.path.dirname(path)
    return sorted(n for n in os.listdir(d) if not n.startswith(".")) if os.path.isdir(d) else []


class Output:
    """An output path inside its case folder. Runs start in the folder with
    the relative path: the native file stores the command line, which must
    match the reference run's."""

    def __init__(self, folder, rel):
        self.folder, self.rel, self.path = folder, rel, os.path.join(folder, rel)

    def reset(self):
        shutil.rmtree(self.folder, ignore_errors=True)
        os.makedirs(os.path.join(self.folder, "case") if self.rel.startswith("case/") else self.folder)


def start(o, args=CASE):
    return subprocess.Popen([immerse, "refine", *args, "-o", o.rel], cwd=o.folder, stdout=subprocess.DEVNULL)


def run(o, args=CASE):
    return start(o, args).wait()


def wait_for_temporary(p, o):
    while p.poll() is None and not temporaries(o.path):
        time.sleep(0.0002)
    return bool(temporaries(o.path))


def kill_at(o, delay, after_temp):
    """Starts a run and SIGKILLs it `delay` s after its start, or after its
    temporary appears. Returns whether the temporary existed at the kill."""
    p = start(o)
    if after_temp:
        wait_for_temporary(p, o)
    time.sleep(delay)
    seen = bool(temporaries(o.path))
    p.send_signal(signal.SIGKILL)
    p.wait()
    return seen


with tempfile.TemporaryDirectory() as tmp:
    for rel in OUTPUTS:
        poly = rel.endswith("polyMesh")
        ref, old, out = (Output(os.path.join(tmp, x, rel.replace("/", "_")), rel) for x in ("ref", "old", "work"))
        for o in (ref, old, out):
            o.reset()
        # A complete run, timed: the whole run and how long its temporary
        # exists; and a different previous output.
        t0 = time.monotonic()
        p = start(ref)
        wait_for_temporary(p, ref)
        t1 = time.monotonic()
        ok = p.wait() == 0
        total, window = time.monotonic() - t0, time.monotonic() - t1
        ok = ok and run(old, OLD) == 0
        check(ok and snapshot(ref.path) is not None, f"{rel}: reference runs ({total:.2f} s, writing {window:.2f} s)")

        for previous in (False, True):
            what = f"{rel}, {'over a previous output' if previous else 'no previous output'}"
            bad, seen, finished, left = [], 0, 0, 0
            for i in range(2 * TRIALS):
                out.reset()
                if previous:
                    (shutil.copytree if poly else shutil.copy2)(old.path, out.path)
                before = snapshot(out.path)
                after_temp = i % 2 == 1
                # Odd trials after the temporary appears (the first at once).
                delay = (0 if i == 1 else rng.uniform(0, window)) if after_temp else rng.uniform(0, 1.1 * total)
                seen += kill_at(out, delay, after_temp)
                now = snapshot(out.path)
                complete = now is not None and same_content(out.path, ref.path)
                finished += complete
                left += len(temporaries(out.path))
                if not (now == before or complete):
                    bad.append(f"trial {i}: {'a partial' if now is not None else 'no'} output")
                names = visible(out.path)
                want = [os.path.basename(out.path)] if now is not None else []
                if names != want and not (poly and names == []):  # constant/ may stay, empty
                    bad.append(f"trial {i}: unexpected entries {names}")
            check(not bad, f"{what}: {2 * TRIALS} kills ({seen} while the temporary existed, {finished} after the "
                  f"rename), the output is the previous one or complete {bad[:3]}")
            check(seen > 0, f"{what}: kills landed while the temporary existed")
            print(f"       {left} temporaries left behind by the kills", flush=True)

        # The next successful run removes temporaries of dead processes.
        for _ in range(20):
            if temporaries(out.path):
                break
            kill_at(out, 0, True)
        stale = temporaries(out.path)
        rc = run(out, OLD)
        check(stale and rc == 0 and temporaries(out.path) == [],
              f"{rel}: the next run removes {len(stale)} stale temporaries")

        # A live (stopped) run's temporary survives another run's clean-up,
        # and that run then completes.
        p = start(out)
        wait_for_temporary(p, out)
        p.send_signal(signal.SIGSTOP)
        live = temporaries(out.path)
        kept = run(out, OLD) == 0 and all(n in temporaries(out.path) for n in live)
        p.send_signal(signal.SIGCONT)
        rc = p.wait()
        check(live and kept and rc == 0 and same_content(out.path, ref.path) and temporaries(out.path) == [],
              f"{rel}: a running process's temporary is left alone, and that run completes")

print(f"{sum(results)} passed, {len(results) - sum(results)} failed")
sys.exit(0 if all(results) else 1)
