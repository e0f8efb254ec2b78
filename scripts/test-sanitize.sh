#!/usr/bin/env bash
# Builds immerse and its tests with AddressSanitizer (and LeakSanitizer) and
# UndefinedBehaviorSanitizer into build-asan/ (gcc, RelWithDebInfo) and runs
# the whole CTest suite. Any sanitizer report fails the test that caused it.
#   SANITIZE_JOBS=N   build jobs (default: all cores)
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/install-deps.sh
jobs=${SANITIZE_JOBS:-$(nproc)}
cmake -S . -B build-asan -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DIMMERSE_SANITIZE=address,undefined >/dev/null
cmake --build build-asan -j"$jobs"

# The CLI tests run the sanitized immerse from Python and check its exit
# status: a report must exit with a status no test expects (99), not with
# 1 (bad input). The external checkers they run (checkMesh, cgnscheck,
# pvbatch) are not sanitized and ignore these variables.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:exitcode=99:detect_leaks=1:strict_string_checks=1"
export UBSAN_OPTIONS="halt_on_error=1:abort_on_error=0:exitcode=99:print_stacktrace=1"
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan-suppressions.txt:print_suppressions=0"
cd build-asan
ctest --output-on-failure -j"$(nproc)"
echo "sanitizer job: ${SECONDS} s"
