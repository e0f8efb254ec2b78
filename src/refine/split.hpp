// One split pass: every flagged cell is replaced, in place, by the paper's
// children (split_tables.hpp). New nodes on edges and quad faces are created
// once and found again by topology (Midpoints); boundary faces are handed to
// the children that lie on them, with their tag.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "mesh/mesh.hpp"
#include "refine/midpoints.hpp"
#include "refine/split_tables.hpp"

namespace immerse {

struct SplitMap {
  // first[c]: index in the new mesh of old cell c, or of its first child;
  // first[nOld] = number of new cells. Children of c are first[c]..first[c+1).
  // 32 bits: a partition holds fewer than 2^31 cells (check_partition_cells).
  FillLater<std::int32_t> first;
};

// Splits the flagged cells of `m` (flag[c] != 0) and returns the new mesh.
// Takes `m` by value: pass it with std::move to reuse its node array.
// `kind` chooses the paper's isotropic splits or the in-plane ones
// (split_tables.hpp).
Mesh split_cells(Mesh m, std::span<const std::uint8_t> flag, Midpoints& mids,
                 SplitMap* map = nullptr, SplitKind kind = SplitKind::Isotropic);

// What becomes of the midpoint maps: kept with this pass's nodes, or
// emptied once the new nodes have their ids, before the new cells are
// written (the split's peak), for a caller that rebuilds them from the
// interface rows (midpoints_of_masters).
enum class SplitMaps { Kept, Dropped };

// The same, leaving m's cells and boundary in place (for passes that need the
// old and the new cells together); m's nodes, patches and input tags move to
// the result.
Mesh split_cells_from(Mesh& m, std::span<const std::uint8_t> flag, Midpoints& mids,
                      SplitMap* map = nullptr, SplitKind kind = SplitKind::Isotropic,
                      SplitMaps maps = SplitMaps::Kept);

}  // namespace immerse
