// The split kernel (refine/split.hpp) alone: every cell of a mesh split once,
// as in a pass that flags everything. Counter "children/s" per thread count
// (arg); the target is 10 million children per second per core.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include "bodies.hpp"
#include "refine/split.hpp"

namespace {

using namespace immerse;

// range(0): threads.
void run_split(benchmark::State& state, const Mesh& mesh) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, state.range(0));
  const std::vector<std::uint8_t> flag(mesh.num_cells(), 1);
  Index children = 0;
  {  // one split untimed: the timed ones reuse its memory (micro/main.cpp)
    Mesh copy = mesh;
    Midpoints mids;
    benchmark::DoNotOptimize(split_cells(std::move(copy), flag, mids).xyz.data());
  }
  for (auto _ : state) {
    state.PauseTiming();
    Mesh copy = mesh;  // split_cells consumes its input
    Midpoints mids;
    state.ResumeTiming();
    Mesh out = split_cells(std::move(copy), flag, mids);
    children += out.num_cells();
    benchmark::DoNotOptimize(out.xyz.data());
    state.PauseTiming();
    out = Mesh();  // freeing is not the kernel's cost
    state.ResumeTiming();
  }
  state.counters["children/s"] = benchmark::Counter(double(children), benchmark::Counter::kIsRate);
  state.counters["cells_in"] = double(mesh.num_cells());
}

// range(1): cells per side of the box (64: 262,144 hexahedra, 2.1 million children).
void BM_split_hex(benchmark::State& state) {
  run_split(state, bench::box(state.range(1)));
}

// The demo's hybrid channel (tetrahedra, pyramids, prisms, hexahedra), split
// twice first so that the kernel sees as many cells (333,000) as in the box.
void BM_split_hybrid(benchmark::State& state) {
  static const Mesh mesh = [] {
    Mesh m = read_gmsh(IMMERSE_SOURCE_DIR "/examples/hybrid/hybrid.geo");
    for (int k = 0; k < 2; ++k) {
      Midpoints mids;
      const std::vector<std::uint8_t> all(m.num_cells(), 1);
      m = split_cells(std::move(m), all, mids);
    }
    return m;
  }();
  run_split(state, mesh);
}

}  // namespace

BENCHMARK(BM_split_hex)->ArgNames({"threads", "n"})->ArgsProduct({{1, 2}, {32, 64}})
    ->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_split_hybrid)->ArgName("threads")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();
