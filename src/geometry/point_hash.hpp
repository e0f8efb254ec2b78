// A hash of a point's three coordinates, bit by bit: for the tables that
// join equal vertices (closed_surface.cpp's weld, the distance tree's
// vertex cache). Equal bits hash alike; callers that join -0.0 with 0.0
// add 0.0 to the coordinates first.
#pragma once
#include <cstdint>
#include <cstring>

namespace immerse {

inline std::uint64_t point_hash(const double* p) {
  std::uint64_t h = 0x9e3779b97f4a7c15ull;
  for (int d = 0; d < 3; ++d) {
    std::uint64_t b;
    std::memcpy(&b, p + d, 8);
    h = (h ^ b) * 0xff51afd7ed558ccdull;
    h ^= h >> 33;
  }
  return h;
}

}  // namespace immerse
