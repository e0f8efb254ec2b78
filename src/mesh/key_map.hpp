// A flat open-addressing hash map from a 64-bit key to a node index, used to
// find shared and hanging nodes by topology (an edge's or a face's corner
// ids), never by coordinates. Linear probing over one array; no per-entry
// allocation. Keys must not be kEmpty.
#pragma once
#include <cstdint>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "mesh/mesh.hpp"

namespace immerse {

class KeyMap {
public:
  static constexpr std::uint64_t kEmpty = ~std::uint64_t(0);

  // Returns the value for key, or -1.
  Index find(std::uint64_t key) const {
    if (slots_.empty()) return -1;
    for (std::size_t i = hash(key) & mask_;; i = (i + 1) & mask_) {
      if (slots_[i].key == key) return slots_[i].value;
      if (slots_[i].key == kEmpty) return -1;
    }
  }
  // Inserts (key, value) if key is absent; returns the value stored.
  Index insert(std::uint64_t key, Index value) {
    if (2 * (size_ + 1) > slots_.size()) grow();
    for (std::size_t i = hash(key) & mask_;; i = (i + 1) & mask_) {
      if (slots_[i].key == key) return slots_[i].value;
      if (slots_[i].key == kEmpty) {
        slots_[i] = {key, value};
        ++size_;
        return value;
      }
    }
  }
  std::size_t size() const { return size_; }

private:
  struct Slot {
    std::uint64_t key;
    Index value;
  };
  static std::size_t hash(std::uint64_t k) {
    // splitmix64 finaliser: good spread for packed id pairs.
    k ^= k >> 30;
    k *= 0xbf58476d1ce4e5b9ULL;
    k ^= k >> 27;
    k *= 0x94d049bb133111ebULL;
    k ^= k >> 31;
    return std::size_t(k);
  }
  void grow() {
    std::vector<Slot> old = std::move(slots_);
    const std::size_t cap = old.empty() ? 1024 : 2 * old.size();
    slots_.assign(cap, Slot{kEmpty, -1});
    mask_ = cap - 1;
    size_ = 0;
    for (const Slot& s : old)
      if (s.key != kEmpty) insert(s.key, s.value);
  }
  std::vector<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

// Keys for the nodes the splits create on shared entities. Ids must fit in 32
// bits (checked where meshes are built: 4 billion nodes per partition).
inline std::uint64_t edge_key(Index a, Index b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(a) << 32) | std::uint64_t(b);
}
// A quadrilateral face is identified by its smallest corner and the corner
// opposite to it, which is the same whichever cell the face is seen from.
inline std::uint64_t quad_key(const Index q[4]) {
  int i = 0;
  for (int k = 1; k < 4; ++k)
    if (q[k] < q[i]) i = k;
  return (std::uint64_t(q[i]) << 32) | std::uint64_t(q[(i + 2) & 3]);
}

inline constexpr Index kMaxNodeId = (Index(1) << 32) - 2;

}  // namespace immerse
