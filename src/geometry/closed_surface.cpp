#include "geometry/closed_surface.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>

#include "core/default_init.hpp"
#include "core/parallel_arrays.hpp"
#include "geometry/point_hash.hpp"

namespace immerse {
namespace {

using Point = std::array<double, 3>;

// Corner k (= 3 * triangle + corner); + 0.0 turns -0.0 into 0.0: the same
// point, which must hash alike.
Point corner(const Surface& s, std::size_t k) {
  return {s.tri[3 * k] + 0.0, s.tri[3 * k + 1] + 0.0, s.tri[3 * k + 2] + 0.0};
}
std::size_t next_corner(std::size_t k) { return k % 3 == 2 ? k - 2 : k + 1; }

// Vertex ids by welding: each corner is looked up in an open-addressing
// table by its point's hash and takes as its vertex the first corner put
// there with the same coordinates (compared exactly, so the hash decides
// only how long the probes are). On a closed surface every vertex has two
// corners at least (the edge out of a lone corner, to a, would need its
// reverse from a, but the corner's edge in comes from its triangle's third
// vertex), so there are at most 3F / 2 vertices: a table of 2F slots is
// never more than three quarters full, and a surface with more vertices,
// or one that fills the table, is open.
//
// Then every directed edge (a, b) must be used once and its reverse (b, a)
// once. Each corner at a vertex v gives one edge out of v, to the next
// corner's vertex, and one into v, from the previous corner's: so v has as
// many edges in as out, and the surface is closed exactly when, at every v,
// the ends of the edges out are the starts of the edges in, with no vertex
// twice and none v itself (an edge of length zero). Both lists are placed
// side by side per vertex and compared there, in cache.
//
// A vertex is named by a corner, not by its slot: the corners of one point
// lie close in most files (neighbouring triangles come together), so the
// groups of neighbouring vertices do too.
//
// It replaced directed edges keyed by their end points' 64-bit hashes,
// bucketed as 24-byte records, whose groups read the corners' coordinates
// at random to tell shared hashes apart: 2.5-3 times slower
// (bench/micro BM_is_closed: 70-85 -> 28-32 ms for the paper's cylinder,
// 186-220 -> 73 ms for a million triangles; shuffled triangles 139 -> 90 ms)
// and 38 against 21 MB of fresh memory for the paper's cylinder.
template <class Hash>
bool closed_by_welding(const Surface& s, Hash&& hash) {
  const std::size_t n = s.size();
  if (n == 0 || 3 * n >= (std::size_t(1) << 31)) return false;  // corner ids below 2^31
  const std::size_t corners = 3 * n;
  const std::size_t slots = std::bit_ceil(2 * n);
  const std::size_t mask = slots - 1;
  // An entry: the point's hash's top half, and its first corner + 1 (0: empty).
  FillLater<std::uint64_t> table(slots);
  parallel_fill(table, std::uint64_t(0));
  FillLater<std::uint32_t> vertex(corners);
  std::atomic<std::size_t> vertices{0};
  std::atomic<bool> too_many{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, corners, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    std::size_t added = 0;
    for (std::size_t k = r.begin(); k < r.end() && !too_many.load(std::memory_order_relaxed); ++k) {
      const Point p = corner(s, k);
      const std::uint64_t h = hash(p.data());
      const std::uint64_t mine = (h & ~std::uint64_t(0xffffffff)) | (k + 1);
      // The home slot from a mix of the whole hash: the tests' hashes vary
      // in their top bits alone.
      std::size_t i = std::size_t(((h ^ (h >> 29)) * 0xbf58476d1ce4e5b9ull) >> 17) & mask;
      bool found = false;
      for (std::size_t probes = 0; probes < slots && !found; ++probes, i = (i + 1) & mask) {
        std::atomic_ref<std::uint64_t> slot(table[i]);
        std::uint64_t e = slot.load(std::memory_order_acquire);
        if (e == 0) {
          if (slot.compare_exchange_strong(e, mine, std::memory_order_acq_rel)) {
            vertex[k] = std::uint32_t(k);
            ++added;
            found = true;
            break;
          }
          // e is now the entry of the corner that took the slot first
        }
        const std::size_t first = std::size_t(e & 0xffffffff) - 1;
        if ((e >> 32) == (h >> 32) && corner(s, first) == p) {
          vertex[k] = std::uint32_t(first);
          found = true;
        }
      }
      if (!found) {  // the table is full
        too_many.store(true);
        return;
      }
    }
    if (2 * (vertices.fetch_add(added, std::memory_order_relaxed) + added) > corners) too_many.store(true);
  });
  if (too_many.load()) return false;
  table = FillLater<std::uint64_t>();
  // Each vertex's corners counted, each vertex's place from the counts,
  // then both edges of every corner put in their vertex's next place; after
  // that at[v] is where v's edges end, and they begin at at[v - 1].
  FillLater<std::uint32_t> at(corners);
  parallel_fill(at, std::uint32_t(0));
  tbb::parallel_for(std::size_t(0), corners, [&](std::size_t k) {
    std::atomic_ref<std::uint32_t>(at[vertex[k]]).fetch_add(1, std::memory_order_relaxed);
  });
  std::uint32_t sum = 0;
  for (std::size_t v = 0; v < corners; ++v) {
    const std::uint32_t c = at[v];
    at[v] = sum;
    sum += c;
  }
  FillLater<std::uint32_t> out(corners), in(corners);
  tbb::parallel_for(std::size_t(0), corners, [&](std::size_t k) {
    const std::uint32_t pos = std::atomic_ref<std::uint32_t>(at[vertex[k]]).fetch_add(1, std::memory_order_relaxed);
    out[pos] = vertex[next_corner(k)];
    in[pos] = vertex[next_corner(next_corner(k))];  // the previous corner
  });
  std::atomic<bool> open{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, corners, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t v = r.begin(); v < r.end() && !open.load(std::memory_order_relaxed); ++v) {
      const std::size_t b = v ? at[v - 1] : 0, e = at[v];
      if (b == e) continue;  // not a vertex's first corner
      std::sort(out.begin() + b, out.begin() + e);
      std::sort(in.begin() + b, in.begin() + e);
      for (std::size_t j = b; j < e; ++j)
        if (out[j] != in[j] || out[j] == v || (j > b && out[j] == out[j - 1])) {
          open.store(true);
          break;
        }
    }
  });
  return !open.load();
}

}  // namespace

bool is_closed(const Surface& s) {
  return closed_by_welding(s, [](const double* p) { return point_hash(p); });  // a lambda: inlined
}

bool is_closed_with_hash(const Surface& s, PointHash hash) { return closed_by_welding(s, hash); }

}  // namespace immerse
