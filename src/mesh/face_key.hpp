// A face identified by its sorted corner ids, packed into 128 bits (ids fit
// in 32 bits; a triangle's missing fourth id is 0xffffffff, which no node
// has). The same key whichever cell the face is seen from; exact to compare
// and cheap to sort.
#pragma once
#include <compare>
#include <cstdint>

#include "mesh/mesh.hpp"

namespace immerse {

struct FaceKey {
  std::uint64_t hi = 0, lo = 0;
  auto operator<=>(const FaceKey&) const = default;
};

inline FaceKey make_face_key(const Index* n, int k) {
  std::uint64_t a[4] = {0xffffffffu, 0xffffffffu, 0xffffffffu, 0xffffffffu};
  for (int i = 0; i < k; ++i) {
    // Insertion sort of at most 4 ids.
    const std::uint64_t v = std::uint64_t(n[i]);
    int j = i;
    for (; j > 0 && a[j - 1] > v; --j) a[j] = a[j - 1];
    a[j] = v;
  }
  return {(a[0] << 32) | a[1], (a[2] << 32) | a[3]};
}

}  // namespace immerse
