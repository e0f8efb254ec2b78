#!/usr/bin/env bash
# Installs what is missing, builds, and refines the shipped demo case
# (examples/hybrid): a hybrid Gmsh background with all four element types,
# a refinement box and a sphere.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
mkdir -p build/demo/openfoam/system
# A minimal OpenFOAM case around the polyMesh, so that checkMesh can read it.
for f in controlDict fvSchemes fvSolution; do
  cp examples/openfoam/system/$f build/demo/openfoam/system/
done
./build/immerse refine examples/hybrid/case.toml
echo
./build/immerse info build/demo/hybrid.h5
cat <<'MSG'

The refined mesh is build/demo/hybrid.h5, and the same mesh in the other formats
beside it (hybrid.fsdm.h5, hybrid.cgns, hybrid.msh, openfoam/constant/polyMesh).
  ParaView 5.11+: File > Open, choose "VTKHDF Reader" (the file holds a /VTKHDF
  group); colour by "level". From pvpython: VTKHDFReader(FileName='build/demo/hybrid.h5').
  OpenFOAM: (export WM_PROJECT_DIR=/usr/share/openfoam; checkMesh -case build/demo/openfoam)
  Layout of the files: docs/format.md. Change the case: examples/hybrid/case.toml, docs/config.md.
MSG
