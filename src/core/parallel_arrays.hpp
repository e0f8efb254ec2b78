// Large arrays made by all threads. On the virtual machines immerse runs on,
// memory first touched by one thread is slow to fault in
// (docs/architecture.md, "Memory is time"), so an array that is filled or
// copied whole is filled or copied in parallel, and keys are grouped in
// buckets filled in parallel rather than by one global sort.
#pragma once
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <span>
#include <vector>

#include "core/default_init.hpp"

namespace immerse {

// Sets every element of v to x, from all threads.
template <class T, class A>
void parallel_fill(std::vector<T, A>& v, const T& x) {
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, v.size(), 1 << 16), [&](const tbb::blocked_range<std::size_t>& r) {
    std::fill(v.begin() + r.begin(), v.begin() + r.end(), x);
  });
}

// Grows v to n elements (n >= v.size()), its elements copied from all
// threads into the new array; the new ones are left for the caller to write
// (resize() would copy and first touch the new array from one thread).
template <class T>
void parallel_grow(FillLater<T>& v, std::size_t n) {
  FillLater<T> grown;
  grown.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, v.size(), 1 << 16), [&](const tbb::blocked_range<std::size_t>& r) {
    std::copy(v.begin() + r.begin(), v.begin() + r.end(), grown.begin() + r.begin());
  });
  v.swap(grown);
}

// Records grouped by bucket: bucket b holds rec[start[b], start[b + 1]),
// sorted, so the result does not depend on the threads.
template <class Rec>
struct Buckets {
  std::vector<std::size_t> start;
  FillLater<Rec> rec;
  std::size_t size() const { return start.size() - 1; }
  std::span<Rec> operator[](std::size_t b) { return {rec.data() + start[b], rec.data() + start[b + 1]}; }
};

// Groups the records that produce(i, emit) makes for i in [0, n), emit(b,
// rec) putting rec in bucket b < buckets; produce is called twice for each
// i, from any thread, and must emit the same records both times. A counting
// pass, a prefix sum over the buckets, a pass that writes each record at its
// bucket's next slot, then a sort of each bucket: no global sort, for keys
// whose buckets hold a few records each.
template <class Rec, class Produce>
Buckets<Rec> bucket_records(std::size_t n, std::size_t buckets, const Produce& produce) {
  std::vector<std::atomic<std::uint32_t>> fill(buckets);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    produce(i, [&](std::size_t b, const Rec&) { fill[b].fetch_add(1, std::memory_order_relaxed); });
  });
  Buckets<Rec> out;
  out.start.assign(buckets + 1, 0);
  for (std::size_t b = 0; b < buckets; ++b) {
    out.start[b + 1] = out.start[b] + fill[b].load(std::memory_order_relaxed);
    fill[b].store(0, std::memory_order_relaxed);
  }
  out.rec.resize(out.start[buckets]);
  tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
    produce(i, [&](std::size_t b, const Rec& r) {
      out.rec[out.start[b] + fill[b].fetch_add(1, std::memory_order_relaxed)] = r;
    });
  });
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, buckets, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t b = r.begin(); b < r.end(); ++b) std::sort(out[b].begin(), out[b].end());
  });
  return out;
}

}  // namespace immerse
