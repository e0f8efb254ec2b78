// Large arrays on transparent huge pages. On the virtual machines immerse
// runs on, the first touch of a 4 KiB page costs 10-20 µs, and the mesh
// arrays are touched once each: a third of a big run went to page faults.
// glibc puts its large allocations on huge pages when the tunable
// glibc.malloc.hugetlb=1 is set, but reads it only at start-up, so the
// command sets it and executes itself again, once. IMMERSE_SMALL_PAGES=1
// turns this off.
#pragma once

namespace immerse {

// Returns only if nothing was done (already set, turned off, or exec failed).
void prefer_huge_pages(char** argv);

}  // namespace immerse
