#!/usr/bin/env bash
# Builds the libFuzzer targets (clang, ASan+UBSan) into build-fuzz/ and runs
# each for SECONDS of CPU time (default 60), one job each, one after
# another, at low priority. Prints the CPU seconds each target used and the
# total.
#   scripts/fuzz.sh [SECONDS] [TARGET...]      targets: stl config native_h5
# New inputs go to build-fuzz/corpus/TARGET (the seeds in fuzz/corpus stay
# as they are); crashes, leaks and timeouts to build-fuzz/artifacts/TARGET/.
# Exit status 1 if any target found something. docs/fuzzing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:-60}
shift || true
targets=("$@")
[ ${#targets[@]} -eq 0 ] && targets=(stl config native_h5)

./scripts/install-deps.sh --fuzz
if [ ! -f build-fuzz/build.ninja ]; then
  # -O1 -g without NDEBUG: the debug-only IMMERSE_ASSERTs are checked too.
  CC=clang CXX=clang++ cmake -S . -B build-fuzz -G Ninja -DIMMERSE_FUZZ=ON -DIMMERSE_TESTS=OFF \
    -DIMMERSE_SANITIZE=address,undefined -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DCMAKE_C_FLAGS_RELWITHDEBINFO="-O1 -g" -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -g" >/dev/null
fi
nice -n 19 cmake --build build-fuzz -j"${FUZZ_BUILD_JOBS:-1}" --target "${targets[@]/#/fuzz_}"

# Leaks are findings too, except inside the unsanitized system libraries.
export LSAN_OPTIONS="suppressions=$PWD/scripts/lsan-suppressions.txt:print_suppressions=0"
export UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1"
export ASAN_OPTIONS="abort_on_error=1:detect_leaks=1"
total=0
found=0
TIMEFORMAT='%U %S'
for t in "${targets[@]}"; do
  mkdir -p "build-fuzz/corpus/$t" "build-fuzz/artifacts/$t"
  log="build-fuzz/fuzz_$t.log"
  : >"$log"
  echo "== fuzz_$t: ${seconds} CPU seconds (log $log)"
  # SECONDS is CPU time: on a shared machine the fuzzer gets less than the
  # wall time, so it is restarted (corpus kept) until it has used its share.
  cpu=0
  status=0
  keep_going=()
  # libhdf5 itself crashes on some corrupt files (docs/fuzzing.md): record
  # those and go on, so the time is spent on the rest of the reader too.
  # And malloc returns NULL for the huge sizes a corrupt file makes libhdf5
  # ask for, as glibc does (our own `new` still reports them).
  asan="$ASAN_OPTIONS"
  if [ "$t" = native_h5 ]; then
    keep_going=(-fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1)
    asan="$ASAN_OPTIONS:allocator_may_return_null=1"
  fi
  before=$(ls "build-fuzz/artifacts/$t" | wc -l)
  while [ "$status" -eq 0 ] && [ "$cpu" -lt "$seconds" ]; do
    # bash's `time` reports the CPU seconds of the fuzzer and its children.
    { time ASAN_OPTIONS="$asan" nice -n 19 "build-fuzz/fuzz/fuzz_$t" -max_total_time=$((seconds - cpu)) -timeout=30 \
        -rss_limit_mb=2048 -print_final_stats=1 -artifact_prefix="build-fuzz/artifacts/$t/" \
        "${keep_going[@]}" "build-fuzz/corpus/$t" "fuzz/corpus/$t" >>"$log" 2>&1; } \
        2>"build-fuzz/cpu_$t" || status=$?
    used=$(tail -1 "build-fuzz/cpu_$t" | awk '{printf "%.0f", $1 + $2}')
    cpu=$((cpu + (used > 0 ? used : 1)))
  done
  total=$((total + cpu))
  grep -E '^#[0-9]+' "$log" | tail -1 || true
  after=$(ls "build-fuzz/artifacts/$t" | wc -l)
  if [ "$status" -ne 0 ] || [ "$after" -gt "$before" ]; then
    found=1
    echo "fuzz_$t: FOUND something (exit $status), $((after - before)) new in build-fuzz/artifacts/$t:"
    ls -t "build-fuzz/artifacts/$t" | head -n $((after - before))
    grep -m3 -E 'ERROR|runtime error|fuzz:' "$log" || true
  fi
  echo "fuzz_$t: ${cpu} CPU seconds"
done
echo "total: ${total} CPU seconds ($((total / 60)) CPU minutes)"
exit "$found"
