#include "geometry/closed_surface.hpp"

#include <tbb/parallel_sort.h>

#include <array>
#include <cstdint>
#include <vector>

namespace immerse {

bool is_closed(const Surface& s) {
  const std::size_t n = s.size();
  if (n == 0 || 3 * n >= (std::size_t(1) << 31)) return false;  // ids below 2^31: keys fit below
  // Vertex ids: corners sorted by coordinates, equal ones numbered alike.
  struct Corner {
    std::array<double, 3> p;
    std::uint32_t at;  // 3 * triangle + corner
  };
  std::vector<Corner> c(3 * n);
  for (std::size_t k = 0; k < 3 * n; ++k) c[k] = {{s.tri[3 * k], s.tri[3 * k + 1], s.tri[3 * k + 2]}, std::uint32_t(k)};
  tbb::parallel_sort(c.begin(), c.end(), [](const Corner& a, const Corner& b) { return a.p < b.p; });
  std::vector<std::uint32_t> id(3 * n);
  std::uint32_t next = 0;
  for (std::size_t k = 0; k < c.size(); ++k) {
    if (k > 0 && c[k].p != c[k - 1].p) ++next;
    id[c[k].at] = next;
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
