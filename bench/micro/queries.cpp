// The geometric queries alone: the triangle/cell crossing test
// (BodyIndex::crosses), the mask's point queries (WindingNumber and
// BodyIndex::distance), its closedness test and the index's build, against
// the suite's cylinders. Items are queries (triangles for the closedness
// test and the build); with ->Threads(2) the rate is the two threads'
// together (target: 20 million point queries per second on 2 cores,
// 1-million-triangle body).
#include <benchmark/benchmark.h>

#include <cmath>

#include "bodies.hpp"
#include "geometry/body_index.hpp"
#include "geometry/closed_surface.hpp"
#include "geometry/winding_number.hpp"
#include "refine/split.hpp"

namespace {

using namespace immerse;

// The paper's cylinder: 628 x 350 rings, 440,856 triangles of about 5e-3.
const Surface& paper_cylinder() {
  static const Surface s = bench::cylinder(628, 350);
  return s;
}
const Surface& million_cylinder() {
  static const Surface s = bench::cylinder_1m();
  return s;
}

// The cells of a 64 x 64 x 32 box of size 1/32 around the cylinder, in
// order; about 3 % are crossed (counter "crossed"), the rest are rejected by
// the tree, as in the first body pass over a background.
void BM_crosses_hex(benchmark::State& state) {
  static const BodyIndex index(paper_cylinder());
  static const Mesh mesh = [] {
    CartesianSpec spec;
    spec.lo = {-1, -1, 0};
    spec.hi = {1, 1, 1};
    spec.cells = {64, 64, 32};
    return make_cartesian(spec);
  }();
  Index c = 0, crossed = 0;
  for (auto _ : state) {
    crossed += index.crosses(mesh, c, Criterion::Exact);
    c = c + 1 == mesh.num_cells() ? 0 : c + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["crossed"] = double(crossed) / double(state.iterations());
}

// The same test on general cells (tetrahedra fans): the demo's hybrid
// channel, split once, against its sphere.
void BM_crosses_hybrid(benchmark::State& state) {
  static const BodyIndex index(read_stl(IMMERSE_SOURCE_DIR "/examples/hybrid/sphere.stl"));
  static const Mesh mesh = [] {
    Mesh m = read_gmsh(IMMERSE_SOURCE_DIR "/examples/hybrid/hybrid.geo");
    Midpoints mids;
    const std::vector<std::uint8_t> all(m.num_cells(), 1);
    return split_cells(std::move(m), all, mids);
  }();
  Index c = 0, crossed = 0;
  for (auto _ : state) {
    crossed += index.crosses(mesh, c, Criterion::Exact);
    c = c + 1 == mesh.num_cells() ? 0 : c + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["crossed"] = double(crossed) / double(state.iterations());
}

// Points where the mask asks: anywhere in the box around the body, in a
// shell of +-0.01 around its wall (cut cells' centres and nodes), or within
// 0.05 of its axis, where every side triangle is about equally far (the
// closest-point search's worst case).
enum Where { Box = 0, Wall = 1, Axis = 2 };
const std::vector<double>& points(int where) {
  static const std::vector<double> box = [] {
    const double lo[3] = {-1, -1, 0}, hi[3] = {1, 1, 1};
    return bench::random_points(1 << 20, lo, hi);
  }();
  auto shell = [](double r0, double r1) {
    const double lo[3] = {r0, 0, 0}, hi[3] = {r1, 2 * M_PI, 1};
    std::vector<double> p = bench::random_points(1 << 20, lo, hi);
    for (std::size_t i = 0; i < p.size(); i += 3) {
      const double r = p[i], t = p[i + 1];
      p[i] = r * std::cos(t), p[i + 1] = r * std::sin(t);
    }
    return p;
  };
  static const std::vector<double> wall = shell(0.49, 0.51), axis = shell(0, 0.05);
  return where == Box ? box : where == Wall ? wall : axis;
}

void BM_winding(benchmark::State& state) {
  static const WindingNumber wn(million_cylinder());
  const std::vector<double>& p = points(int(state.range(0)));
  const std::size_t n = p.size() / 3;
  std::size_t i = std::size_t(state.thread_index()) * 7919 % n, inside = 0;
  for (auto _ : state) {
    inside += wn.inside(p.data() + 3 * i);
    i = i + 1 == n ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  benchmark::DoNotOptimize(inside);
}

// range(1): cutoff in thousandths, 0 for an unbounded query.
void BM_distance(benchmark::State& state) {
  static const BodyIndex index(million_cylinder());
  const std::vector<double>& p = points(int(state.range(0)));
  const double cutoff = state.range(1) ? double(state.range(1)) / 1000 : INFINITY;
  const std::size_t n = p.size() / 3;
  std::size_t i = std::size_t(state.thread_index()) * 7919 % n;
  double sum = 0;
  for (auto _ : state) {
    sum += index.distance(p.data() + 3 * i, cutoff);
    i = i + 1 == n ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  benchmark::DoNotOptimize(sum);
}

// The mask's crossing count for a cut cell (geometry/mask.cpp,
// label_by_crossings): the triangles near a segment's box, then the
// segment's crossings of them, from a point of the wall shell to one
// half a level-4 cell (1/128) away along each axis, as from a cut cell's
// corner to its centre. Items are segments.
void BM_crossing_count(benchmark::State& state) {
  static const BodyIndex index(million_cylinder());
  const std::vector<double>& p = points(Wall);
  const std::size_t n = p.size() / 3;
  constexpr double half = 1.0 / 256;
  std::size_t i = std::size_t(state.thread_index()) * 7919 % n;
  std::vector<std::int32_t> among;
  long crossings = 0;
  for (auto _ : state) {
    const double* a = p.data() + 3 * i;
    const double b[3] = {a[0] + half, a[1] - half, a[2] + half};
    const double lo[3] = {a[0], b[1], a[2]}, hi[3] = {b[0], a[1], b[2]};
    among.clear();
    index.near_box(lo, hi, among);
    const double* x[1] = {b};
    int change;
    bool ok;
    index.winding_changes(a, x, 1, among, &change, &ok);
    crossings += ok && change != 0;
    i = i + 1 == n ? 0 : i + 1;
  }
  state.SetItemsProcessed(state.iterations());
  state.counters["crossing"] = double(crossings) / double(state.iterations());
}

// The closedness test the mask runs on every body before it labels by
// regions (geometry/closed_surface.hpp): range(0) 0 the paper's cylinder,
// 1 the million-triangle one. Items are triangles.
void BM_is_closed(benchmark::State& state) {
  const Surface& s = state.range(0) ? million_cylinder() : paper_cylinder();
  bool closed = true;
  for (auto _ : state) closed = closed && is_closed(s);
  if (!closed) state.SkipWithError("the cylinder is closed");
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(s.size()));
}

// The body's index, built as every run builds it before its first body
// pass (the distance tree, on all cores): range(0) as for BM_is_closed.
// Items are triangles.
void BM_index_build(benchmark::State& state) {
  const Surface& s = state.range(0) ? million_cylinder() : paper_cylinder();
  std::size_t triangles = 0;
  for (auto _ : state) {
    const BodyIndex index(s);
    triangles = index.triangles();
  }
  if (triangles != s.size()) state.SkipWithError("the index holds every triangle");
  state.SetItemsProcessed(std::int64_t(state.iterations()) * std::int64_t(s.size()));
}

}  // namespace

BENCHMARK(BM_index_build)->ArgName("million")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_is_closed)->ArgName("million")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_crosses_hex)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_crosses_hybrid)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_crossing_count)->Threads(1)->Threads(2)->UseRealTime();
// where: 0 box, 1 wall, 2 axis.
BENCHMARK(BM_winding)->ArgName("where")->DenseRange(Box, Axis)->Threads(1)->Threads(2)->UseRealTime();
BENCHMARK(BM_distance)->ArgNames({"where", "cutoff_milli"})->ArgsProduct({{Box, Wall, Axis}, {0, 50}})
    ->Threads(1)->Threads(2)->UseRealTime();
