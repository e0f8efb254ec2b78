#!/usr/bin/env bash
# Generates the suite's inputs into build/bench/inputs, reproducibly, and
# reuses them while their recipe is unchanged (bench/README.md):
# the cylinder STLs, the hybrid background (.msh), the hexahedral background
# as an OpenFOAM polyMesh for snappyHexMesh. Needs build/immerse.
#   bench/make_inputs.sh [--immerse PATH]
set -euo pipefail
cd "$(dirname "$0")/.."
exec /usr/bin/python3 bench/suite.py inputs "$@"
