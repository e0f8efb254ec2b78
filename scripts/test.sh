#!/usr/bin/env bash
# Installs what is missing, builds immerse and its tests, and runs the whole
# suite under CTest (unit tests, end-to-end command-line tests, h5py read-back).
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
./scripts/build.sh
cd build
ctest --output-on-failure -j"$(nproc)"
