// Large arrays from mappings of their own, whose pages outlive them.
//
// Each pass replaces the mesh's arrays by larger ones. On the heap, a freed
// array leaves a hole that the next, larger one does not fit: the heap grows
// past the arrays alive (the suite's level-6 case held 647 MB at its peak in
// a heap of 770-910 MB). Returning freed arrays to the system instead (a
// mapping each, as glibc does above its mmap threshold) makes every new
// array fault in fresh pages, which on the machines measured costs more than
// the work of a small run (the suite's re-mesh: refinement 0.25-0.29 s on the
// heap, 0.39-0.43 s with glibc's threshold at 4 MiB). Here a freed array's
// mapping is kept, and the next large array takes its pages over: a
// smaller one a part of it, a larger one every kept block it can hold,
// moved side by side into its place by mremap (page tables move, no bytes
// are copied). Nothing is lost to holes and few pages are faulted in twice.
// What stays kept is bounded (big_blocks_kept_limit), so that a long
// session does not hold the memory of its largest pass for good.
//
// The pool is process-wide, like malloc beneath it, and thread-safe; it
// changes where arrays live, never what they hold.
#pragma once
#include <cstddef>

namespace immerse {

// Arrays of at least this many bytes come from the pool (DefaultInit).
inline constexpr std::size_t kBigBlockBytes = std::size_t(4) << 20;

// A block of at least `bytes` bytes (>= kBigBlockBytes), on transparent huge
// pages where the system allows; its contents are undefined (a reused
// block's old bytes, or zeros). Throws std::bad_alloc when no memory is left.
void* big_allocate(std::size_t bytes);
// Gives back a block from big_allocate(bytes), with the same `bytes`.
void big_free(void* p, std::size_t bytes) noexcept;

// Bytes in blocks handed out and not yet freed, kept for reuse, and the
// most that may stay kept now.
std::size_t big_blocks_in_use() noexcept;
std::size_t big_blocks_kept() noexcept;
std::size_t big_blocks_kept_limit() noexcept;

}  // namespace immerse
