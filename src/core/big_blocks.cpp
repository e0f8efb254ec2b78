#include "core/big_blocks.hpp"

#include <sys/mman.h>

#include <algorithm>
#include <cstdint>
#include <mutex>
#include <new>
#include <unordered_map>
#include <vector>

namespace immerse {
namespace {

// Blocks are whole huge pages: a kept block's pages then serve any array.
constexpr std::size_t kUnit = std::size_t(2) << 20;

std::size_t rounded(std::size_t bytes) { return (bytes + kUnit - 1) / kUnit * kUnit; }

struct Block {
  char* p;
  std::size_t bytes;
};

struct Pool {
  std::mutex lock;
  // Every kept block lies in one mapping (mremap moves nothing across two).
  std::vector<Block> kept;  // oldest first
  std::size_t kept_bytes = 0, in_use = 0;
  // The mappings a block handed out is made of, where it is several (kept
  // blocks moved side by side): freed, each is kept on its own.
  std::unordered_map<char*, std::vector<Block>> pieces;

  // What may stay kept: a pass frees its old arrays just after making the
  // new ones, and the next pass's arrays (or the mask's, after the
  // refinement) take them over; beyond as much as is in use, kept pages
  // are memory a session holds for nothing. (With an eighth of it, the
  // re-mesh faulted evicted pages in again: 0.30-0.37 s of system time,
  // against 0.10-0.18 s with half.)
  std::size_t kept_limit() const { return std::max(std::size_t(128) << 20, in_use); }

  void take(std::size_t i) {
    kept_bytes -= kept[i].bytes;
    kept.erase(kept.begin() + std::ptrdiff_t(i));
  }
  void keep(char* p, std::size_t bytes) {
    kept.push_back({p, bytes});
    kept_bytes += bytes;
  }
};

Pool& pool() {
  static Pool* p = new Pool;  // never destroyed: arrays may be freed during exit
  return *p;
}

// A new mapping of `bytes` (a multiple of kUnit) at an address aligned to
// kUnit: a huge page must sit on such a boundary, and pages moved by
// mremap between boundaries would be split into small ones.
char* fresh(std::size_t bytes) {
  void* p = mmap(nullptr, bytes + kUnit, PROT_READ | PROT_WRITE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  if (p == MAP_FAILED) throw std::bad_alloc();
  const std::uintptr_t at = (std::uintptr_t(p) + kUnit - 1) / kUnit * kUnit;
  const std::size_t head = at - std::uintptr_t(p);
  if (head) munmap(p, head);
  if (kUnit - head) munmap(reinterpret_cast<char*>(at) + bytes, kUnit - head);
  return reinterpret_cast<char*>(at);
}

}  // namespace

void* big_allocate(std::size_t bytes) {
  if (bytes > std::size_t(-1) / 2) throw std::bad_alloc();  // rounded() would wrap
  const std::size_t n = rounded(bytes);
  Pool& P = pool();
  std::lock_guard<std::mutex> g(P.lock);
  char* out = nullptr;
  // The smallest kept block that holds n, its rest kept.
  std::size_t best = P.kept.size();
  for (std::size_t i = 0; i < P.kept.size(); ++i)
    if (P.kept[i].bytes >= n && (best == P.kept.size() || P.kept[i].bytes < P.kept[best].bytes)) best = i;
  if (best < P.kept.size()) {
    const Block b = P.kept[best];
    P.take(best);
    if (b.bytes > n) P.keep(b.p + n, b.bytes - n);
    out = b.p;
  } else {
    // Else a new place, and the kept blocks moved into it side by side,
    // largest first, for as much of it as they cover: their pages serve
    // whatever the sizes, and only the rest is faulted in.
    out = fresh(n);  // throws std::bad_alloc
    std::vector<Block> made;  // the mappings `out` is made of, in order
    std::size_t at = 0;
    while (at < n) {
      std::size_t i = P.kept.size();  // the largest that still fits
      for (std::size_t k = 0; k < P.kept.size(); ++k)
        if (P.kept[k].bytes <= n - at && (i == P.kept.size() || P.kept[k].bytes > P.kept[i].bytes)) i = k;
      if (i == P.kept.size()) break;
      const Block b = P.kept[i];
      P.take(i);
      if (mremap(b.p, b.bytes, b.bytes, MREMAP_MAYMOVE | MREMAP_FIXED, out + at) == MAP_FAILED) {
        munmap(b.p, b.bytes);  // its place in `out` stays fresh
        continue;
      }
      made.push_back({out + at, b.bytes});
      at += b.bytes;
    }
    if (!made.empty()) {
      if (at < n) made.push_back({out + at, n - at});  // the fresh rest, one mapping
      P.pieces[out] = std::move(made);
    }
  }
  P.in_use += n;
  madvise(out, n, MADV_HUGEPAGE);  // advice only: without THP, small pages
  return out;
}

void big_free(void* p, std::size_t bytes) noexcept {
  if (!p) return;
  const std::size_t n = rounded(bytes);
  Pool& P = pool();
  std::vector<Block> drop;
  {
    std::lock_guard<std::mutex> g(P.lock);
    P.in_use -= n;
    if (auto it = P.pieces.find(static_cast<char*>(p)); it != P.pieces.end()) {
      for (const Block& b : it->second) P.keep(b.p, b.bytes);
      P.pieces.erase(it);
    } else {
      P.keep(static_cast<char*>(p), n);
    }
    while (P.kept_bytes > P.kept_limit()) {
      drop.push_back(P.kept.front());
      P.take(0);
    }
  }
  for (const Block& b : drop) munmap(b.p, b.bytes);
}

std::size_t big_blocks_in_use() noexcept {
  Pool& P = pool();
  std::lock_guard<std::mutex> g(P.lock);
  return P.in_use;
}

std::size_t big_blocks_kept() noexcept {
  Pool& P = pool();
  std::lock_guard<std::mutex> g(P.lock);
  return P.kept_bytes;
}

std::size_t big_blocks_kept_limit() noexcept {
  Pool& P = pool();
  std::lock_guard<std::mutex> g(P.lock);
  return P.kept_limit();
}

}  // namespace immerse
