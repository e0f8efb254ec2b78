// A flat open-addressing hash map from a 64-bit key to a node index, used to
// find shared and hanging nodes by topology (an edge's or a face's corner
// ids), never by coordinates. Open addressing over one array (probe()); no
// per-entry allocation. Keys must not be kEmpty.
//
// Layout by place. A key packs two node ids (edge_key, quad_key); its place
// is their sum. A pass over the cells in order meets keys whose places move
// forward together, so a table laid out by place (lay_out: one region of
// slots per bucket of 64 places, sized for the keys the bucket is to get)
// keeps a pass's accesses in a few windows that stay in cache, where a hash
// over the whole table sends each one far (the hexahedral split spent most
// of three of its four phases on such loads). Within its region a key's home
// is hashed. Keys of no region, and all keys before a layout, are homed over
// the whole table.
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <span>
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
    const Slot& s = slots_[probe(key, [&](std::size_t i) { return slots_[i].key == key || slots_[i].key == kEmpty; })];
    return s.key == key ? s.value : -1;
  }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return slots_.size(); }
  // Starts loading key's slot into cache: a pass that looks up many keys
  // issues these first, so that the memory accesses overlap.
  void prefetch(std::uint64_t key) const {
    if (!slots_.empty()) __builtin_prefetch(&slots_[home(key)], 1);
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
  // A table laid out by place keeps its layout, every region scaled alike.
  void reserve(std::size_t expected, std::size_t bound) {
    const std::size_t need = std::max(bound + 1, (3 * expected + 1) / 2);
    if (slots_.size() >= need) return;
    if (slots_.empty()) return rehash(std::max(need, std::size_t(1024)));  // never laid out yet
    // Grown by a quarter at least, so that rounds asking a little more each
    // rehash rarely; no power of two: home() and probe() scale a hash to
    // any size.
    const double f = std::max(1.25, double(need) / double(slots_.size()));
    for (std::size_t& s : start_) s = std::size_t(double(s) * f);
    rehash(std::max({need, std::size_t(double(slots_.size()) * f), start_.empty() ? 0 : start_.back() + 1024}));
  }
  // Lays the table out by place, for a pass that will claim claims[b] keys
  // (counting repeats) in bucket b (bucket() of their keys): bucket
  // b's region gets per_claim slots a claim and per_key a key already held.
  // Probing slows where a region gets more keys than it has slots, but the
  // table never fills: its users reserve() the bound they need.
  static constexpr int kPlaceBits = 6;
  // A key's bucket of places, and how many buckets keys between `nodes`
  // nodes fall in.
  static std::size_t bucket(std::uint64_t key) { return ((key >> 32) + (key & 0xffffffffu)) >> kPlaceBits; }
  static std::size_t buckets_for(Index nodes) { return ((2 * std::size_t(nodes)) >> kPlaceBits) + 1; }
  void lay_out(std::span<const std::uint32_t> claims, double per_claim, double per_key) {
    const std::size_t nb = claims.size();
    std::vector<std::atomic<std::uint32_t>> held(nb + 1);  // last: keys of no bucket
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, slots_.size(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t i = r.begin(); i < r.end(); ++i)
        if (slots_[i].key != kEmpty) held[std::min(bucket(slots_[i].key), nb)].fetch_add(1, std::memory_order_relaxed);
    });
    std::vector<std::size_t> start(nb + 1);
    std::size_t at = 0;
    for (std::size_t b = 0; b < nb; ++b) {
      start[b] = at;
      at += std::size_t(per_claim * claims[b] + per_key * held[b].load(std::memory_order_relaxed) + 0.999);
    }
    start[nb] = at;
    // The rest, for keys of no bucket.
    at += std::size_t(per_key * held[nb].load(std::memory_order_relaxed)) + 1024;
    start_ = std::move(start);
    rehash(at);
  }
  // Returns the slot that holds key (see "Slots" below).
  std::size_t claim(std::uint64_t key, std::int64_t tag, std::size_t& added) {
    return claim_from(home(key), key, tag, added);
  }
  // The same from key's home (home_of): a pass that prefetches its keys'
  // homes and claims them after hashes each key once. A home holds until
  // the next reserve() or lay_out() (a rehash); a stale one would insert
  // the key again.
  std::size_t home_of(std::uint64_t key) const { return home(key); }
  std::size_t claim_from(std::size_t home, std::uint64_t key, std::int64_t tag, std::size_t& added) {
    Slot& s = slot_for(home, key, added);
    std::atomic_ref<Index> v(s.value);
    Index cur = v.load(std::memory_order_relaxed);
    const Index mine = kPending + tag;
    while (cur < 0 && (cur == kUnset || cur > mine) && !v.compare_exchange_weak(cur, mine, std::memory_order_relaxed)) {
    }
    return std::size_t(&s - slots_.data());
  }
  void claimed(std::size_t n) { size_ += n; }
  // Concurrent insertion of a key whose value all its inserters know alike
  // (a hanging node that several interface rows name): the first stores it,
  // with no owner to find. Returns false, and keeps the value held, where
  // the key holds another. claimed() after, as for claim().
  bool put_same(std::uint64_t key, Index value, std::size_t& added) {
    std::atomic_ref<Index> v(slot_for(key, added).value);
    Index cur = kUnset;
    if (v.compare_exchange_strong(cur, value, std::memory_order_relaxed)) return true;
    return cur == value;
  }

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
    return &slots_[probe(key, [&](std::size_t i) { return slots_[i].key == key; })];
  }
  // The slot holding key, inserting it atomically if absent (and counting
  // that in `added`).
  Slot& slot_for(std::uint64_t key, std::size_t& added) { return slot_for(home(key), key, added); }
  Slot& slot_for(std::size_t home, std::uint64_t key, std::size_t& added) {
    return slots_[probe_from(home, key, [&](std::size_t i) {
      std::atomic_ref<std::uint64_t> k(slots_[i].key);
      std::uint64_t cur = k.load(std::memory_order_acquire);
      if (cur == key) return true;
      if (cur == kEmpty && k.compare_exchange_strong(cur, key, std::memory_order_acq_rel)) {
        ++added;
        return true;
      }
      return cur == key;
    })];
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
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, old.size(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
      std::size_t added = 0;
      for (std::size_t i = r.begin(); i < r.end(); ++i)
        if (old[i].key != kEmpty) slot_for(old[i].key, added).value = old[i].value;
    });
  }
  // The first slot key is probed at: hashed within its bucket's region, or
  // over the rest of the table (the whole table before a layout).
  std::size_t home(std::uint64_t key) const {
    std::size_t lo = 0, end = slots_.size();
    if (!start_.empty()) {
      const std::size_t b = bucket(key);
      if (b + 1 < start_.size() && start_[b + 1] > start_[b]) {
        lo = start_[b];
        end = start_[b + 1];
      } else {
        lo = start_.back();  // the rest, which lay_out and reserve keep at 1024 slots or more
      }
    }
    return lo + std::size_t(((hash(key) >> 32) * (end - lo)) >> 32);  // end - lo < 2^32 (split.cpp checks)
  }
  std::size_t next(std::size_t i) const { return i + 1 == slots_.size() ? 0 : i + 1; }
  // The slots a key may be in, in order, until done(slot): kNearby from its
  // home; then kJumps slots hashed over the whole table; then on from the
  // last. A region that gets more keys than it has slots thus sends the
  // excess anywhere, where a free slot is as likely as the table is empty,
  // rather than into its neighbours, whose own keys would then overflow in
  // turn (with plain linear probing, a pass that split every third cell of a
  // box took 20,000 probes a claim).
  static constexpr int kNearby = 16, kJumps = 8;
  template <class Done>
  std::size_t probe(std::uint64_t key, const Done& done) const {
    return probe_from(home(key), key, done);
  }
  template <class Done>
  std::size_t probe_from(std::size_t i, std::uint64_t key, const Done& done) const {
    for (int n = 0; n < kNearby; ++n, i = next(i))
      if (done(i)) return i;
    std::uint64_t h = key;
    for (int n = 0; n < kJumps; ++n) {
      h = hash(h + 0x9e3779b97f4a7c15ULL);
      i = std::size_t(((h & 0xffffffffu) * slots_.size()) >> 32);
      if (done(i)) return i;
    }
    for (;; i = next(i))
      if (done(i)) return i;
  }
  static std::uint64_t hash(std::uint64_t k) {
    // splitmix64 finaliser: good spread for packed id pairs.
    k ^= k >> 30;
    k *= 0xbf58476d1ce4e5b9ULL;
    k ^= k >> 27;
    k *= 0x94d049bb133111ebULL;
    k ^= k >> 31;
    return k;
  }
  FillLater<Slot> slots_;
  std::vector<std::size_t> start_;  // region of place bucket b: [start_[b], start_[b + 1]); empty: no layout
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
