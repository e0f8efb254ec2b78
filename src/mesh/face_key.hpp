// A face identified by its sorted corner ids (triangles padded with -1): the
// same key whichever cell the face is seen from.
#pragma once
#include <array>
#include <cstdint>
#include <functional>

#include "mesh/mesh.hpp"

namespace immerse {

using FaceKey = std::array<Index, 4>;

inline FaceKey make_face_key(const Index* n, int k) {
  FaceKey a{-1, -1, -1, -1};
  for (int i = 0; i < k; ++i) {
    // Insertion sort of at most 4 ids.
    Index v = n[i];
    int j = i;
    for (; j > 0 && a[j - 1] > v; --j) a[j] = a[j - 1];
    a[j] = v;
  }
  return a;
}

inline std::uint64_t face_key_hash(const FaceKey& k) {
  std::uint64_t h = 0x9e3779b97f4a7c15ULL;
  for (Index v : k) {
    h ^= std::uint64_t(v) + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
    h *= 0xff51afd7ed558ccdULL;
  }
  return h ^ (h >> 33);
}

struct FaceKeyHash {
  std::size_t operator()(const FaceKey& k) const { return std::size_t(face_key_hash(k)); }
};

}  // namespace immerse
