// The micro-benchmarks' main: the allocator tuned as the command tunes it
// (app/malloc_tuning.hpp), so that a kernel is timed on memory the process
// reuses, as in a run, rather than on fresh pages each iteration: on the
// virtual machines measured a first touch costs more than the kernel itself.
#include <benchmark/benchmark.h>

#include "app/malloc_tuning.hpp"

int main(int argc, char** argv) {
  immerse::tune_malloc(argv);  // re-executes once with the tunables set
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
