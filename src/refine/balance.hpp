// 2:1 face balance: no face may join cells two or more levels apart. A cell
// about to be split (level l -> l+1) next to a master at level l-1 forces that
// master to split too; repeated to a fixed point (chains of coarse cells).
#pragma once
#include <cstdint>
#include <vector>

#include "refine/interfaces.hpp"

namespace immerse {

// Adds flags to `flag` until the split keeps faces 2:1. Returns the number
// of cells it flagged.
Index balance_flags(const Interfaces& ifs, std::vector<std::uint8_t>& flag);

}  // namespace immerse
