// The pool of large blocks (core/big_blocks.hpp): blocks are whole, aligned
// and disjoint; a freed block's pages serve the next allocation, whether it
// is smaller (the rest stays kept) or larger (kept blocks moved side by
// side into it); what is kept is bounded; and vectors on the pool keep
// their contents through growth as on the heap.
#include <gtest/gtest.h>

#include <tbb/parallel_for.h>

#include <cstdint>
#include <cstring>
#include <numeric>
#include <vector>

#include "core/big_blocks.hpp"
#include "core/default_init.hpp"
#include "core/memory.hpp"

using namespace immerse;

namespace {

constexpr std::size_t kMiB = std::size_t(1) << 20;

// Writes a pattern of `seed` over the whole block and checks it back.
void fill(void* p, std::size_t bytes, std::uint64_t seed) {
  auto* w = static_cast<std::uint64_t*>(p);
  for (std::size_t i = 0; i < bytes / 8; ++i) w[i] = seed * 0x9e3779b97f4a7c15ull + i;
}
bool holds(const void* p, std::size_t bytes, std::uint64_t seed) {
  const auto* w = static_cast<const std::uint64_t*>(p);
  for (std::size_t i = 0; i < bytes / 8; ++i)
    if (w[i] != seed * 0x9e3779b97f4a7c15ull + i) return false;
  return true;
}

}  // namespace

TEST(BigBlocks, BlocksAreAlignedWritableAndCounted) {
  const std::size_t used = big_blocks_in_use();
  void* a = big_allocate(5 * kMiB + 3);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(a) % (2 * kMiB), 0u);  // on a huge-page boundary
  EXPECT_EQ(big_blocks_in_use(), used + 6 * kMiB);                   // whole huge pages
  fill(a, 5 * kMiB, 1);
  EXPECT_TRUE(holds(a, 5 * kMiB, 1));
  EXPECT_GE(heap_in_use(), double(big_blocks_in_use()));  // the memory guard counts the pool
  big_free(a, 5 * kMiB + 3);
  EXPECT_EQ(big_blocks_in_use(), used);
}

// Takes every kept block into one held block (the pool is the process's:
// other tests leave blocks kept), so that a test starts with none kept.
struct Drained {
  std::size_t bytes = big_blocks_kept() + 2 * kMiB;
  void* p = big_allocate(bytes);
  ~Drained() { big_free(p, bytes); }
};

TEST(BigBlocks, AFreedBlockServesASmallerOneAndKeepsItsRest) {
  const Drained d;
  ASSERT_EQ(big_blocks_kept(), 0u);
  void* a = big_allocate(40 * kMiB);
  big_free(a, 40 * kMiB);
  EXPECT_EQ(big_blocks_kept(), 40 * kMiB);
  void* b = big_allocate(10 * kMiB);  // from a's pages
  EXPECT_EQ(b, a);
  EXPECT_EQ(big_blocks_kept(), 30 * kMiB);  // the rest, kept
  fill(b, 10 * kMiB, 2);
  EXPECT_TRUE(holds(b, 10 * kMiB, 2));
  big_free(b, 10 * kMiB);
}

TEST(BigBlocks, KeptBlocksMoveSideBySideIntoALargerOne) {
  // Two blocks freed: a larger allocation takes both (no kept block holds it
  // alone), and their bytes land in it without overlapping.
  const Drained d;
  void* a = big_allocate(8 * kMiB);
  void* b = big_allocate(12 * kMiB);
  fill(a, 8 * kMiB, 4);
  big_free(a, 8 * kMiB);
  big_free(b, 12 * kMiB);
  ASSERT_EQ(big_blocks_kept(), 20 * kMiB);
  const std::size_t n = 26 * kMiB;
  void* c = big_allocate(n);
  EXPECT_EQ(big_blocks_kept(), 0u);  // both moved into c
  // Their pages, not copies: b's first (the larger), then a's, whose
  // bytes are still there.
  EXPECT_TRUE(holds(static_cast<char*>(c) + 12 * kMiB, 8 * kMiB, 4));
  fill(c, n, 3);
  EXPECT_TRUE(holds(c, n, 3));
  // c is three mappings (b's, a's, and the fresh rest): freed, each is kept
  // on its own, and a larger block takes all three back in the same order,
  // with their pages. (Kept as one block spanning the three, they move on
  // this machine's kernel too, but not where mremap moves one mapping only.)
  big_free(c, n);
  ASSERT_EQ(big_blocks_kept(), n);
  void* e = big_allocate(n + 4 * kMiB);
  EXPECT_EQ(big_blocks_kept(), 0u);
  EXPECT_TRUE(holds(e, n, 3));
  big_free(e, n + 4 * kMiB);
}

TEST(BigBlocks, WhatStaysKeptIsBounded) {
  // Freeing far more than is in use keeps no more than the pool's limit,
  // which with little in use is far below what was freed.
  std::vector<void*> blocks;
  for (int i = 0; i < 12; ++i) blocks.push_back(big_allocate(32 * kMiB));
  for (void* p : blocks) big_free(p, 32 * kMiB);
  EXPECT_LT(big_blocks_kept_limit(), 12 * 32 * kMiB);
  EXPECT_LE(big_blocks_kept(), big_blocks_kept_limit());
  EXPECT_GT(big_blocks_kept(), 0u);
}

TEST(BigBlocks, ThreadsGetDisjointBlocks) {
  // Blocks allocated and freed from many threads at once: each keeps the
  // pattern written to it while the others write theirs.
  const int n = 48;
  std::vector<void*> p(n);
  std::vector<std::size_t> bytes(n);
  tbb::parallel_for(0, n, [&](int i) {
    bytes[i] = std::size_t(4 + i % 7) * kMiB;
    p[i] = big_allocate(bytes[i]);
    fill(p[i], bytes[i], std::uint64_t(100 + i));
    if (i % 3 == 0) {  // churn: freed and allocated again while others run
      big_free(p[i], bytes[i]);
      p[i] = big_allocate(bytes[i]);
      fill(p[i], bytes[i], std::uint64_t(100 + i));
    }
  });
  for (int i = 0; i < n; ++i) EXPECT_TRUE(holds(p[i], bytes[i], std::uint64_t(100 + i))) << i;
  tbb::parallel_for(0, n, [&](int i) { big_free(p[i], bytes[i]); });
}

TEST(BigBlocks, VectorsOnThePoolKeepTheirContents) {
  // Grown by push_back across the pool's threshold and past the reuse of
  // kept blocks, a vector holds what was put in, as on the heap.
  FillLater<std::int64_t> a;
  Pooled<std::int32_t> b(3 * kMiB, 7);  // value-initialised, 12 MiB
  for (std::int64_t i = 0; i < std::int64_t(3 * kMiB); ++i) a.push_back(i * 3);
  FillLater<std::int64_t>().swap(a);  // freed: its blocks are kept
  for (std::int64_t i = 0; i < std::int64_t(5 * kMiB); ++i) a.push_back(i * 5);
  for (std::int64_t i = 0; i < std::int64_t(5 * kMiB); ++i)
    if (a[std::size_t(i)] != i * 5) FAIL() << i;
  EXPECT_EQ(std::accumulate(b.begin(), b.end(), std::int64_t(0)), std::int64_t(7) * std::int64_t(3 * kMiB));
}
