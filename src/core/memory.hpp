// The memory guard: refinement refuses, before it allocates, to build a mesh
// that would not fit. The estimate is what the process holds already (the
// heap in use: the mesh so far, the bodies' indexes) plus the bytes a split
// adds per output cell at its peak, with a margin. Those are about 120 (the
// new mesh, its adjacency and interfaces, the split's own arrays); the
// suite's peaks are 113-148 bytes per output cell from 3 M cells up, with
// the mask and in every format (bench/README.md, twelfth stop).
// Re-measure it when the core changes.
#pragma once
#include <string>

namespace immerse {

inline constexpr double kPeakBytesPerCell = 250;

// Bytes the heap holds in use now (glibc's count; 0 where it has none).
double heap_in_use();

// The memory the system can give without swapping (MemAvailable), in bytes.
double available_memory();

// "12.3 GiB"
std::string gib(double bytes);

// Throws InputError(origin, ...) naming `what`, the cell count, the estimate
// and the limit when `cells` output cells would need more than `limit` bytes
// on top of the heap in use.
void check_memory(double cells, double limit, const std::string& origin, const std::string& what);

}  // namespace immerse
