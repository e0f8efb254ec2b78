// How glibc's malloc serves the mesh arrays. On the virtual machines immerse
// runs on, the first touch of a 4 KiB page costs 10-20 µs, and each pass
// allocates its arrays anew: a third of a big run went to page faults. Five
// tunables fix that, and glibc reads them only at start-up, so the command
// sets them and executes itself again, once:
//   glibc.malloc.hugetlb=1          large allocations on transparent huge pages;
//   glibc.malloc.mmap_max=0         large blocks come from the heap, not from a
//                                   fresh mmap (zeroed by the kernel) each time;
//   glibc.malloc.trim_threshold=2^62  freed blocks stay in the heap, so the next
//                                   pass reuses pages already faulted in;
//   glibc.malloc.arena_max=1        the worker threads allocate from that heap
//                                   too: their own arenas are mapped heaps that
//                                   glibc trims, and what one thread freed there
//                                   no other reused (level-6 mask: peak 803-806
//                                   MiB against 809-850, wall 3.0-3.3 s against
//                                   3.3-3.5; the passes allocate little inside
//                                   their parallel loops, so the one lock costs
//                                   nothing measurable);
//   glibc.malloc.top_pad=32 MiB     the heap grows 32 MiB at a time: grown by
//                                   the default 128 KiB, its new top seldom
//                                   spans a whole 2 MiB page, so the small
//                                   blocks' pages were faulted 4 KiB at a time
//                                   (re-mesh: 2,208-2,418 faults a run against
//                                   1,776-2,065 with it; the pages are only
//                                   reserved, and touched as blocks use them).
// The peak is unchanged (a pass frees the old mesh only after the new one is
// built). A tunable the user set is kept; IMMERSE_SMALL_PAGES=1 turns all off.
#pragma once

namespace immerse {

// Returns only if nothing was done (all set already, turned off, or exec failed).
void tune_malloc(char** argv);

// Returns the heap's free pages to the system now (malloc_trim), against the
// tunables above: for the one moment a large part of the heap is freed at
// once and not needed again, the Gmsh SDK's model of the mesh it read.
void return_free_heap();

}  // namespace immerse
