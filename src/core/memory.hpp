// The memory guard: refinement refuses, before it allocates, to build a mesh
// that would not fit. Estimates use the peak bytes per output cell measured
// by bench/run_core.sh, with a margin; re-measure it when the core changes.
#pragma once
#include <string>

namespace immerse {

inline constexpr double kPeakBytesPerCell = 450;

// The memory the system can give without swapping (MemAvailable), in bytes.
double available_memory();

// "12.3 GiB"
std::string gib(double bytes);

// Throws InputError(origin, ...) naming `what`, the cell count, the estimate
// and the limit when `cells` output cells would need more than `limit` bytes.
void check_memory(double cells, double limit, const std::string& origin, const std::string& what);

}  // namespace immerse
