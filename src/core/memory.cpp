#include "core/memory.hpp"

#include <malloc.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/big_blocks.hpp"
#include "core/error.hpp"

namespace immerse {

double available_memory() {
  std::ifstream in("/proc/meminfo");
  std::string key;
  double kib = 0;
  std::string unit;
  while (in >> key >> kib >> unit)
    if (key == "MemAvailable:") return kib * 1024;
  // Without /proc: the free physical pages.
  return double(sysconf(_SC_AVPHYS_PAGES)) * double(sysconf(_SC_PAGESIZE));
}

std::string gib(double bytes) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f GiB", bytes / (1024.0 * 1024.0 * 1024.0));
  return buf;
}

double heap_in_use() {
#ifdef __GLIBC__
  const struct mallinfo2 mi = mallinfo2();
  // In the arenas, mapped apart by malloc, and the pool's blocks.
  return double(mi.uordblks) + double(mi.hblkhd) + double(big_blocks_in_use());
#else
  return double(big_blocks_in_use());
#endif
}

void check_memory(double cells, double limit, const std::string& origin, const std::string& what) {
  const double need = heap_in_use() + cells * kPeakBytesPerCell;
  if (limit <= 0 || need <= limit) return;
  std::ostringstream s;
  s.precision(3);
  s << what << " would make about " << cells << " cells, needing about " << gib(need)
    << ", more than the memory limit of " << gib(limit)
    << " (refinement.memory_limit / --memory-limit, in GiB)";
  throw InputError(origin, s.str());
}

}  // namespace immerse
