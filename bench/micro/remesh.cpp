// The optimizer's loop in a session: the suite's re-mesh case (background
// 160 x 160 x 8 over [-10,10]^2 x [0,1], box -1.5,-1.5,-1 .. 6,1.5,2 at
// level 2, the paper's cylinder at level 4, mask and distance cut off at
// 0.1), the box-refined background kept and the body moved every iteration:
// what a process that stays up between evaluations (the Python module to
// come) pays per position. Timed: the copy of the kept background, placing
// and indexing the body with its closedness test, the body passes, mask and
// distance, and with write:1 the native .h5 written to /dev/shm (tmpfs).
// Not timed: reading the background and the STL, which a session does once.
#include <benchmark/benchmark.h>
#include <chrono>
#include <filesystem>

#include "bodies.hpp"
#include "geometry/body_index.hpp"
#include "geometry/closed_surface.hpp"
#include "geometry/mask.hpp"
#include "geometry/placement.hpp"
#include "io/native_h5.hpp"
#include "refine/pipeline.hpp"

namespace {

using namespace immerse;

RefineOptions options() {
  RefineOptions opt;
  opt.boxes.push_back({{-1.5, -1.5, -1}, {6, 1.5, 2}, 2});
  return opt;
}

void BM_remesh_position(benchmark::State& state) {
  static const Surface body = bench::cylinder(628, 350);
  static const RefineResult background = refine(make_cartesian({{-10, -10, 0}, {10, 10, 1}, {160, 160, 8}}), {}, options());
  const RefineOptions opt = options();
  const std::string dir = std::filesystem::is_directory("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path().string();
  const std::string out = dir + "/immerse_bench_remesh.h5";
  Index cells = 0, positions = 0;
  // Seconds per step, summed over the iterations.
  double t[6] = {0, 0, 0, 0, 0, 0};
  auto lap = [clock = std::chrono::steady_clock::now()](double& acc) mutable {
    const auto now = std::chrono::steady_clock::now();
    acc += std::chrono::duration<double>(now - clock).count();
    clock = now;
  };
  for (auto _ : state) {
    lap(t[5]);  // the loop's own overhead, dropped
    Placement p;  // a new position each time, as an optimizer's step
    p.translate = {0.0123 + 1e-3 * double(positions % 16), 0.0071, 0};
    RefineResult kept = background;
    lap(t[0]);
    const Surface placed = place(body, p);
    const bool closed = is_closed(placed);
    const BodyIndex index(placed);
    lap(t[1]);
    // As the command: the cut test of the new cells in the pass that makes them.
    const std::vector<BodyTarget> targets{{"cylinder", &index, 4, {}, 0, nullptr, true}};
    const RefineResult r = refine_more(std::move(kept), targets, opt);
    lap(t[2]);
    const std::vector<BodyQueries> q{{&index, nullptr, closed, &placed, r.body_cut[0]}};
    MaskOptions mo{true, 0.1, false, 4};
    mo.t_cut_before = r.t_body_cut[0];
    const Mask mask = compute_mask(r.mesh, r.interfaces, q, mo, &r.adjacency);
    benchmark::DoNotOptimize(mask.node_distance.data());
    lap(t[3]);
    if (state.range(0)) write_native_h5(out, r.mesh, r.interfaces, {"", "bench"}, &mask);
    lap(t[4]);
    cells = r.mesh.num_cells();
    ++positions;
  }
  state.counters["cells"] = double(cells);
  const char* step[5] = {"copy_s", "index_s", "refine_s", "mask_s", "write_s"};
  for (int k = 0; k < 5; ++k) state.counters[step[k]] = t[k] / double(std::max<Index>(positions, 1));
  state.counters["positions/s"] = benchmark::Counter(double(positions), benchmark::Counter::kIsRate);
  std::filesystem::remove(out);
}

}  // namespace

BENCHMARK(BM_remesh_position)->ArgName("write")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(8);
