#include "geometry/closed_surface.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

namespace immerse {

bool is_closed(const Surface& s) {
  const std::size_t n = s.size();
  if (n == 0 || 3 * n >= (std::size_t(1) << 31)) return false;  // ids below 2^31: keys fit below
  // Vertex ids: corners sorted by a hash of their coordinates (16-byte
  // records sort faster than the coordinates themselves); within a run of
  // equal hashes, equal coordinates are numbered alike.
  struct Corner {
    std::uint64_t hash;
    std::uint32_t at;  // 3 * triangle + corner
  };
  auto point = [&](std::uint32_t k) {
    // + 0.0 turns -0.0 into 0.0: the same point, which must hash alike.
    return std::array<double, 3>{s.tri[3 * std::size_t(k)] + 0.0, s.tri[3 * std::size_t(k) + 1] + 0.0,
                                 s.tri[3 * std::size_t(k) + 2] + 0.0};
  };
  std::vector<Corner> c(3 * n);
  tbb::parallel_for(std::size_t(0), 3 * n, [&](std::size_t k) {
    const std::array<double, 3> p = point(std::uint32_t(k));
    std::uint64_t h = 0x9e3779b97f4a7c15ull;
    for (double x : p) {
      std::uint64_t b;
      std::memcpy(&b, &x, 8);
      h = (h ^ b) * 0xff51afd7ed558ccdull;
      h ^= h >> 33;
    }
    c[k] = {h, std::uint32_t(k)};
  });
  tbb::parallel_sort(c.begin(), c.end(),
                     [](const Corner& a, const Corner& b) { return a.hash < b.hash || (a.hash == b.hash && a.at < b.at); });
  std::vector<std::uint32_t> id(3 * n);
  std::uint32_t next = 0;
  for (std::size_t k = 0; k < c.size();) {
    std::size_t end = k + 1;
    while (end < c.size() && c[end].hash == c[k].hash) ++end;
    // Usually one point per run (a hash collision is the exception).
    for (std::size_t i = k; i < end; ++i) {
      const std::array<double, 3> p = point(c[i].at);
      std::size_t j = k;
      while (j < i && point(c[j].at) != p) ++j;
      id[c[i].at] = j < i ? id[c[j].at] : next++;
    }
    k = end;
  }
  // Directed edges as (min, max, direction): each undirected edge must come
  // exactly twice, once each way.
  std::vector<std::uint64_t> e(3 * n);
  for (std::size_t t = 0; t < n; ++t)
    for (int k = 0; k < 3; ++k) {
      const std::uint64_t a = id[3 * t + k], b = id[3 * t + (k + 1) % 3];
      if (a == b) return false;
      e[3 * t + k] = a < b ? (a << 32) | (b << 1) : (b << 32) | (a << 1) | 1;
    }
  tbb::parallel_sort(e.begin(), e.end());
  for (std::size_t k = 0; k < e.size(); k += 2)
    if (k + 1 >= e.size() || (e[k] >> 1) != (e[k + 1] >> 1) || (e[k] & 1) == (e[k + 1] & 1) ||
        (k + 2 < e.size() && (e[k + 2] >> 1) == (e[k] >> 1)))
      return false;
  return true;
}

}  // namespace immerse
