#include "geometry/closed_surface.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <cstring>
#include <vector>

#include "core/parallel_arrays.hpp"

namespace immerse {
namespace {

using Point = std::array<double, 3>;

// Corner k (= 3 * triangle + corner); + 0.0 turns -0.0 into 0.0: the same
// point, which must hash alike.
Point corner(const Surface& s, std::size_t k) {
  return {s.tri[3 * k] + 0.0, s.tri[3 * k + 1] + 0.0, s.tri[3 * k + 2] + 0.0};
}
std::size_t next_corner(std::size_t k) { return k % 3 == 2 ? k - 2 : k + 1; }

std::uint64_t mix_hash(const double* p) {
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  for (int d = 0; d < 3; ++d) {
    std::uint64_t b;
    std::memcpy(&b, p + d, 8);
    h = (h ^ b) * 0xff51afd7ed558ccdull;
    h ^= h >> 33;
  }
  return h;
}

// The definition itself: vertex ids from a sort of the corners, then every
// undirected edge must come exactly twice, once each way. The fallback of
// the hashed test when two points share a hash.
bool closed_by_vertex_ids(const Surface& s) {
  const std::size_t n = s.size();
  struct Corner {
    std::uint64_t hash;
    std::uint32_t at;
  };
  std::vector<Corner> c(3 * n);
  tbb::parallel_for(std::size_t(0), 3 * n, [&](std::size_t k) {
    const Point p = corner(s, k);
    c[k] = {mix_hash(p.data()), std::uint32_t(k)};
  });
  tbb::parallel_sort(c.begin(), c.end(),
                     [](const Corner& a, const Corner& b) { return a.hash < b.hash || (a.hash == b.hash && a.at < b.at); });
  std::vector<std::uint32_t> id(3 * n);
  std::uint32_t next = 0;
  for (std::size_t k = 0; k < c.size();) {
    std::size_t end = k + 1;
    while (end < c.size() && c[end].hash == c[k].hash) ++end;
    for (std::size_t i = k; i < end; ++i) {  // usually one point per run
      const Point p = corner(s, c[i].at);
      std::size_t j = k;
      while (j < i && corner(s, c[j].at) != p) ++j;
      id[c[i].at] = j < i ? id[c[j].at] : next++;
    }
    k = end;
  }
  // Directed edges as (min, max, direction).
  std::vector<std::uint64_t> e(3 * n);
  for (std::size_t k = 0; k < 3 * n; ++k) {
    const std::uint64_t a = id[k], b = id[next_corner(k)];
    if (a == b) return false;
    e[k] = a < b ? (a << 32) | (b << 1) : (b << 32) | (a << 1) | 1;
  }
  tbb::parallel_sort(e.begin(), e.end());
  for (std::size_t k = 0; k < e.size(); k += 2)
    if (k + 1 >= e.size() || (e[k] >> 1) != (e[k + 1] >> 1) || (e[k] & 1) == (e[k + 1] & 1) ||
        (k + 2 < e.size() && (e[k + 2] >> 1) == (e[k] >> 1)))
      return false;
  return true;
}

// Directed edges keyed by their end points' hashes, grouped in buckets by
// the smaller hash: an edge and its reverse share a key, so each group of
// equal keys must be one edge and its reverse. Where a group's coordinates
// disagree, two points share a hash and the definition decides.
template <class Hash>
bool closed_by_hashes(const Surface& s, Hash&& hash) {
  const std::size_t n = s.size();
  if (n == 0 || 3 * n >= (std::size_t(1) << 31)) return false;  // corner ids below 2^31
  const std::size_t edges = 3 * n;
  struct Edge {
    std::uint64_t lo, hi;
    std::uint32_t from;  // the corner it starts at; it ends at next_corner(from)
    bool operator<(const Edge& o) const {
      return lo < o.lo || (lo == o.lo && (hi < o.hi || (hi == o.hi && from < o.from)));
    }
  };
  auto edge = [&](std::size_t k) {
    const Point a = corner(s, k), b = corner(s, next_corner(k));
    const std::uint64_t ha = hash(a.data()), hb = hash(b.data());
    return Edge{std::min(ha, hb), std::max(ha, hb), std::uint32_t(k)};
  };
  // A few edges a bucket, by the top bits of the smaller hash.
  const int bits = std::max(1, int(std::bit_width(edges / 4)));
  Buckets<Edge> by_hash = bucket_records<Edge>(edges, std::size_t(1) << bits, [&](std::size_t k, auto&& emit) {
    const Edge e = edge(k);
    emit(std::size_t(e.lo >> (64 - bits)), e);
  });
  // open: some edge has no reverse of its own; shared: some group holds
  // points that share a hash (undecided).
  std::atomic<bool> open{false}, shared{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, by_hash.size(), 1024), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end() && !open.load(std::memory_order_relaxed); ++b) {
      const std::span<Edge> group = by_hash[b];
      for (auto i = group.begin(); i < group.end();) {
        auto j = i + 1;
        while (j < group.end() && j->lo == i->lo && j->hi == i->hi) ++j;
        const Point a = corner(s, i->from), b2 = corner(s, next_corner(i->from));
        if (a == b2) {
          open.store(true);  // an edge of length zero
        } else if (j - i == 1) {
          open.store(true);  // nothing else has its end points' hashes: no reverse
        } else if (j - i == 2) {
          const Point c = corner(s, i[1].from), d = corner(s, next_corner(i[1].from));
          if (a == c && b2 == d)
            open.store(true);  // the same edge twice the same way, and nothing else with its hashes
          else if (!(a == d && b2 == c))
            shared.store(true);  // not an edge and its reverse: points share a hash
        } else {
          shared.store(true);  // a duplicate or shared hashes: the definition decides
        }
        i = j;
      }
    }
  });
  if (open.load()) return false;
  return shared.load() ? closed_by_vertex_ids(s) : true;
}

}  // namespace

bool is_closed(const Surface& s) {
  return closed_by_hashes(s, [](const double* p) { return mix_hash(p); });  // a lambda: inlined
}

bool is_closed_with_hash(const Surface& s, PointHash hash) { return closed_by_hashes(s, hash); }

}  // namespace immerse
