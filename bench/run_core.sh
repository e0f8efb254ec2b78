#!/usr/bin/env bash
# Core benchmark: refines a 32^3 Cartesian box around a sphere of 81,920
# triangles to level LEVEL (default 5: about 4.6 million output cells) and
# prints the summary (time per stage and pass, peak memory, bytes per output
# cell) plus the wall time, CPU time and peak RSS measured from outside.
# The mask and distance are left out (--no-mask): bench/run_mask.sh measures them.
#   bench/run_core.sh [LEVEL] [THREADS]
# Needs a built tree (scripts/build.sh). Inputs are generated reproducibly.
set -euo pipefail
cd "$(dirname "$0")/.."
level=${1:-5}
threads=${2:-0}
work=build/bench
mkdir -p "$work"
[ -f "$work/sphere6.stl" ] || /usr/bin/python3 scripts/make_sphere_stl.py "$work/sphere6.stl" \
  --centre 0.5,0.5,0.5 --radius 0.3 --subdivisions 6
args=(refine --cartesian 0,0,0,1,1,1 --cells 32,32,32 --stl "$work/sphere6.stl" --level "$level"
      -o "$work/core_l$level.h5" --no-mask)
[ "$threads" -gt 0 ] && args+=(--threads "$threads")
echo "command: build/immerse ${args[*]}"
/usr/bin/time -f "wall %e s, user %U s, system %S s, peak RSS %M KiB" ./build/immerse "${args[@]}"
ls -l "$work/core_l$level.h5" | awk '{printf "output file %.1f MiB\n", $5 / 1048576}'
