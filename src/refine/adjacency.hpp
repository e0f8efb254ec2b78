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

struct Adjacency {
  FillLater<std::int64_t> code;  // #cells * kMaxFaces; unused faces -1

  static constexpr std::int64_t kBoundary = -1;
  static std::int64_t slave(CellFace master) { return -2 - 2 * master; }
  static std::int64_t master(Index row, int kind) { return -3 - 2 * (row * 4 + kind); }
  static bool is_slave(std::int64_t c) { return c <= -2 && (c & 1) == 0; }
  static bool is_master(std::int64_t c) { return c <= -3 && (c & 1) != 0; }
  static CellFace master_of(std::int64_t c) { return (-2 - c) / 2; }
  static Index row_of(std::int64_t c) { return ((-3 - c) / 2) / 4; }
  static int kind_of(std::int64_t c) { return int(((-3 - c) / 2) % 4); }

  std::int64_t at(Index cell, int face) const { return code[std::size_t(cell) * kMaxFaces + face]; }
};

// The adjacency of a conforming mesh (the input): faces matched once by key;
// the unmatched ones are boundary faces.
Adjacency conforming_adjacency(const Mesh& m);

// After split_cells(old -> now): the new adjacency and interfaces, from the
// old ones, the flags and the split map. Requires a 2:1-balanced flagging
// (InternalError otherwise). Rows come in the order of their master cell and
// face, as find_interfaces() gives them.
void update_adjacency(const Mesh& old, const Adjacency& old_adj, const Interfaces& old_ifs,
                      std::span<const std::uint8_t> flag, const SplitMap& map, const Mesh& now,
                      SplitKind kind, const Midpoints& mids, Adjacency& adj, Interfaces& ifs);

}  // namespace immerse
