#include "refine/balance.hpp"

namespace immerse {
namespace {

// One sweep over one table; returns how many masters it flagged.
Index sweep(const InterfaceTable& t, std::vector<std::uint8_t>& flag) {
  Index added = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    const Index master = t.master[2 * i];
    if (flag[master]) continue;
    for (int s = 0; s < t.slaves_per_row; ++s)
      if (flag[t.slave_cell(i, s)]) {
        flag[master] = 1;
        ++added;
        break;
      }
  }
  return added;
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
