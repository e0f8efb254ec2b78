// A flat open-addressing hash map from a 64-bit key to a node index, used to
// find shared and hanging nodes by topology (an edge's or a face's corner
// ids), never by coordinates. Linear probing over one array; no per-entry
// allocation. Keys must not be kEmpty.
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <utility>
#include <vector>

#include "core/default_init.hpp"
#include "core/error.hpp"
#include "core/parallel_arrays.hpp"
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
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return slots_.size(); }
  // Starts loading key's slot into cache: a pass that looks up many keys
  // issues these first, so that the memory accesses overlap.
  void prefetch(std::uint64_t key) const {
    if (!slots_.empty()) __builtin_prefetch(&slots_[hash(key) & mask_], 1);
  }

  // Concurrent insertion, for a parallel pass that creates shared entities
  // and numbers them afterwards in a fixed order:
  //   reserve(n)           room for n entries in all, so nothing moves;
  //   claim(key, tag, added)
  //                        from any thread: inserts key if absent and keeps
  //                        the smallest tag of the claimants (unless the key
  //                        had a value already); returns the key's slot;
  //                        adds 1 to `added` (the caller's, per chunk) when
  //                        it inserted the key;
  //   claimed(n)           after all claims: the sum of the `added` counts
  //                        (one shared counter would bounce between cores);
  //   owner_at(slot)       after all claims: the smallest tag, or -1 if the
  //                        key had a value already;
  //   set_at(slot, value)  by the owner only, after all claims.
  // Tags are >= 0 and below 2^62. Only reserve() may reallocate.
  void reserve(std::size_t n) { reserve(n, n); }
  // Room for at most `bound` entries, sized for the `expected` ones at most
  // two thirds full (about five probes for a new key, two for a present
  // one): probing slows as the table fills, but never fails below `bound`.
  void reserve(std::size_t expected, std::size_t bound) {
    std::size_t cap = slots_.empty() ? 1024 : slots_.size();
    while (2 * cap < 3 * expected || cap <= bound) cap *= 2;
    if (cap != slots_.size()) rehash(cap);
  }
  // Returns the slot that holds key (see "Slots" below).
  std::size_t claim(std::uint64_t key, std::int64_t tag, std::size_t& added) {
    Slot& s = slot_for(key, added);
    std::atomic_ref<Index> v(s.value);
    Index cur = v.load(std::memory_order_relaxed);
    const Index mine = kPending + tag;
    while (cur < 0 && (cur == kUnset || cur > mine) && !v.compare_exchange_weak(cur, mine, std::memory_order_relaxed)) {
    }
    return std::size_t(&s - slots_.data());
  }
  void claimed(std::size_t n) { size_ += n; }

  // Slots: a pass that claimed a key and reads or sets its value again keeps
  // the slot claim() returned and skips the hashing and probing, until the
  // table is rehashed (epoch() counts the rehashes).
  std::size_t slot_of(std::uint64_t key) const { return std::size_t(find_slot(key) - slots_.data()); }
  std::int64_t owner_at(std::size_t slot) const {
    const Index v = slots_[slot].value;
    return v >= 0 ? -1 : v - kPending;
  }
  Index value_at(std::size_t slot) const { return slots_[slot].value; }
  void set_at(std::size_t slot, Index value) { slots_[slot].value = value; }
  void prefetch_at(std::size_t slot) const { __builtin_prefetch(&slots_[slot], 1); }
  std::size_t epoch() const { return epoch_; }

private:
  struct Slot {
    std::uint64_t key;
    Index value;
  };
  static constexpr Index kUnset = -1;
  static constexpr Index kPending = INT64_MIN;  // pending tag t is stored as kPending + t

  const Slot* find_slot(std::uint64_t key) const {
    for (std::size_t i = hash(key) & mask_;; i = (i + 1) & mask_)
      if (slots_[i].key == key) return &slots_[i];
  }
  // The slot holding key, inserting it atomically if absent (and counting
  // that in `added`).
  Slot& slot_for(std::uint64_t key, std::size_t& added) {
    for (std::size_t i = hash(key) & mask_;; i = (i + 1) & mask_) {
      std::atomic_ref<std::uint64_t> k(slots_[i].key);
      std::uint64_t cur = k.load(std::memory_order_acquire);
      if (cur == key) return slots_[i];
      if (cur == kEmpty && k.compare_exchange_strong(cur, key, std::memory_order_acq_rel)) {
        ++added;
        return slots_[i];
      }
      if (cur == key) return slots_[i];
    }
  }
  // In parallel: the table is the largest fresh array of a pass, and memory
  // first touched by one thread is slow to fault in on a virtual machine
  // (docs/architecture.md, "Memory is time"). Keys are unique, so the
  // concurrent inserts only race for slots; the layout may differ between
  // runs, what find() returns does not.
  void rehash(std::size_t cap) {
    ++epoch_;
    FillLater<Slot> old = std::move(slots_);
    slots_ = FillLater<Slot>();
    slots_.resize(cap);
    parallel_fill(slots_, Slot{kEmpty, kUnset});
    mask_ = cap - 1;
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, old.size(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
      std::size_t added = 0;
      for (std::size_t i = r.begin(); i < r.end(); ++i)
        if (old[i].key != kEmpty) slot_for(old[i].key, added).value = old[i].value;
    });
  }
  static std::size_t hash(std::uint64_t k) {
    // splitmix64 finaliser: good spread for packed id pairs.
    k ^= k >> 30;
    k *= 0xbf58476d1ce4e5b9ULL;
    k ^= k >> 27;
    k *= 0x94d049bb133111ebULL;
    k ^= k >> 31;
    return std::size_t(k);
  }
  FillLater<Slot> slots_;
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
  std::size_t epoch_ = 0;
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
