#include "refine/balance.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <atomic>
#include <functional>

namespace immerse {
namespace {

// One sweep over one table, in parallel; returns how many masters it flagged.
// Threads set flags others may read in the same sweep: that only speeds the
// fixed point up, which is the same whatever the order (flags only grow), and
// each flag is counted by the one exchange that set it.
Index sweep(const InterfaceTable& t, std::vector<std::uint8_t>& flag) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, t.size(), 4096), Index(0),
      [&](const tbb::blocked_range<std::size_t>& r, Index added) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) {
          std::atomic_ref<std::uint8_t> master(flag[t.master_cell(i)]);
          if (master.load(std::memory_order_relaxed)) continue;
          for (int s = 0; s < t.slaves_per_row; ++s)
            if (std::atomic_ref<std::uint8_t>(flag[t.slave_cell(i, s)]).load(std::memory_order_relaxed)) {
              added += master.exchange(1, std::memory_order_relaxed) == 0;
              break;
            }
        }
        return added;
      },
      std::plus<Index>());
}

}  // namespace

Index balance_flags(const Interfaces& ifs, std::vector<std::uint8_t>& flag) {
  // Masters are one level below their slaves, so a chain of n coarser cells
  // needs n sweeps; each sweep only adds flags, so this terminates.
  Index total = 0;
  for (;;) {
    Index added = 0;
    for (const InterfaceTable* t : ifs.all()) added += sweep(*t, flag);
    if (added == 0) return total;
    total += added;
  }
}

}  // namespace immerse
