#!/usr/bin/env bash
# Installs every Debian package immerse needs to build, run and test.
# Idempotent: when everything is present it prints nothing and exits 0.
# --fuzz adds what scripts/fuzz.sh needs (clang and its libFuzzer runtime).
set -euo pipefail

PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libgmsh-dev            # mesh input: MSH 2.2/4.1 ASCII+binary, .geo meshing
  libhdf5-dev            # native and FSDM output (HDF5 + VTKHDF)
  libcgns-dev            # CGNS output
  cgns-convert           # tests: cgnscheck validates the CGNS output
  openfoam               # tests: checkMesh validates the polyMesh output
  paraview python3-paraview   # tests: ParaView's VTKHDF reader opens the native file
  libcgal-dev            # AABB tree and exact predicates for body/cell tests
  libtomlplusplus-dev    # case.toml configuration
  libcli11-dev           # command line
  libtbb-dev             # parallel passes
  libgtest-dev           # unit tests
  python3 python3-h5py python3-numpy   # independent read-back in tests
)
# gcc's ASan/UBSan runtimes (scripts/test-sanitize.sh) come with build-essential.
if [ "${1:-}" = "--fuzz" ]; then
  PACKAGES+=(clang libclang-rt-dev)   # clang; libclang_rt.fuzzer and the sanitizer runtimes
fi

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

SUDO=""
[ "$(id -u)" -ne 0 ] && SUDO="sudo"
echo "installing: ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
