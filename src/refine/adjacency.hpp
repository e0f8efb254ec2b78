// What lies across every cell face, kept through the splits so that each pass
// finds its interfaces from the cells it changed: no global face search, no
// coordinates. One packed code per (cell, local face):
//   >= 0        a conforming face: the neighbour's cell*8 + face
//   -1          a boundary face
//   slave       the face is a hanging sub-face of the master face `mcf`
//   master      the face is the master of row `row` of interface table `kind`
// With 2:1 balance every case a split meets is one of a few (adjacency.cpp).
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "core/default_init.hpp"
#include "mesh/face_match.hpp"
#include "refine/interfaces.hpp"
#include "refine/split.hpp"

namespace immerse {

// 32 bits a code, the size of the mesh's other per-face arrays. A slave code
// holds 2 * (cell*8 + face), so a partition refined with the balance holds at
// most kMaxCells cells (the pipeline checks before every pass); rows, at most
// 1.5 per cell under 2:1, fit with room to spare.
using AdjCode = std::int32_t;

struct Adjacency {
  FillLater<AdjCode> code;  // #cells * kMaxFaces; unused faces -1

  static constexpr Index kMaxCells = (Index(1) << 27) - 1;
  static constexpr AdjCode kBoundary = -1;
  static AdjCode slave(CellFace master) { return AdjCode(-2 - 2 * master); }
  static AdjCode master(Index row, int kind) { return AdjCode(-3 - 2 * (row * 4 + kind)); }
  static bool is_slave(Index c) { return c <= -2 && (c & 1) == 0; }
  static bool is_master(Index c) { return c <= -3 && (c & 1) != 0; }
  static CellFace master_of(Index c) { return (-2 - c) / 2; }
  static Index row_of(Index c) { return ((-3 - c) / 2) / 4; }
  static int kind_of(Index c) { return int(((-3 - c) / 2) % 4); }

  Index at(Index cell, int face) const { return code[std::size_t(cell) * kMaxFaces + face]; }
};

// The adjacency of a conforming mesh (the input): faces matched once by key;
// the unmatched ones are boundary faces.
Adjacency conforming_adjacency(const Mesh& m);

// The adjacency of any mesh with its interfaces (found by a face search and
// the tables), for a consumer given no kept adjacency.
Adjacency adjacency_of(const Mesh& m, const Interfaces& ifs);

// After split_cells(old -> now): the new adjacency and interfaces, from the
// old ones, the flags and the split map. Requires a 2:1-balanced flagging
// (InternalError otherwise). Rows come in the order of their master cell and
// face, as find_interfaces() gives them. A new master's hanging nodes are
// read from its split neighbour's children in `now` (no midpoint maps), and
// so are the old cells' types and corners: the old mesh's cells may be freed
// before the update, the peak of a pass.
void update_adjacency(const Adjacency& old_adj, const Interfaces& old_ifs, std::span<const std::uint8_t> flag,
                      const SplitMap& map, const Mesh& now, SplitKind kind, Adjacency& adj, Interfaces& ifs);

}  // namespace immerse
