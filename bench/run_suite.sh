#!/usr/bin/env bash
# The benchmark suite: snappyHexMesh castellation and immerse on the same
# cylinder case, a scaling series, re-mesh, mask and micro-benchmarks; prints
# one report (bench/README.md). quick takes a few minutes, full much longer.
#   bench/run_suite.sh [quick|full] [--no-snappy] [--level L] [--series 4,5,6]
#                      [--max-gib 20] [--immerse PATH] [--nice N]   (--help: all)
set -euo pipefail
cd "$(dirname "$0")/.."
exec /usr/bin/python3 bench/suite.py run "$@"
