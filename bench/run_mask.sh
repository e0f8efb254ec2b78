#!/usr/bin/env bash
# Mask and distance throughput against a body of about a million triangles:
# a sphere of 1,310,720 triangles (icosahedron subdivided 8 times) in a
# 32^3 box, refined to level LEVEL (default 3), mask with distance and
# without; prints the run summaries' mask lines (queries per second).
#   bench/run_mask.sh [LEVEL]
set -euo pipefail
cd "$(dirname "$0")/.."
level=${1:-3}
work=build/bench
mkdir -p "$work"
[ -f "$work/sphere8.stl" ] || /usr/bin/python3 scripts/make_sphere_stl.py "$work/sphere8.stl" \
  --centre 0.5,0.5,0.5 --radius 0.3 --subdivisions 8
for extra in "" "--distance-cutoff 0.05" "--no-distance"; do
  echo "== mask ${extra:-with full distance}"
  /usr/bin/time -f "wall %e s, peak RSS %M KiB" ./build/immerse refine --cartesian 0,0,0,1,1,1 --cells 32,32,32 \
    --stl "$work/sphere8.stl" --level "$level" -o "$work/mask.h5" $extra | grep -E "output cells|mask|index bodies|read bodies"
done
