#!/usr/bin/env bash
# Installs what is missing, builds, and refines the shipped demo case
# (examples/hybrid): a hybrid Gmsh background with all four element types,
# a refinement box and a sphere.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
mkdir -p build/demo
./build/immerse refine examples/hybrid/case.toml
echo
./build/immerse info build/demo/hybrid.h5
cat <<'MSG'

The refined mesh is build/demo/hybrid.h5.
  ParaView 5.11+: File > Open, choose "VTKHDF Reader" (the file holds a /VTKHDF
  group); colour by "level". From pvpython: VTKHDFReader(FileName='build/demo/hybrid.h5').
  Layout of the file: docs/format.md. Change the case: examples/hybrid/case.toml, docs/config.md.
MSG
