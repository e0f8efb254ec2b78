// Per body, the triangles that can touch the cells a pass queried, kept for
// their children, which the next pass queries (or, at the body's level, the
// mask's cut test: decide_cuts in pipeline.cpp): a child's corners are means
// of its parent's, so it lies in the parent's box and needs only the
// parent's short list instead of a walk of the tree from its root.
//
// Sparse, sorted by cell: late in a run few cells have a list (children at
// the body's level are not queried again), and arrays over every cell were
// most of what a pass allocated for them.
#pragma once
#include <cstdint>
#include <span>
#include <vector>

#include "geometry/body_index.hpp"
#include "mesh/mesh.hpp"
#include "refine/split.hpp"

namespace immerse {

struct TriangleLists {
  // One list for a run of cells: the children of a split cell share their
  // parent's (one entry, not eight).
  // 16 bytes: the mask's cut test keeps a pass's (one per crossed cell,
  // 263,000 at the suite's level 6) through its split's peak.
  struct Entry {
    std::int32_t cell;    // the run's first cell (a partition's cells fit 31 bits)
    std::uint32_t start;  // into tri (join checks that it fits)
    std::int32_t count;   // tri[start .. start+count)
    std::int32_t cells;   // cells cell .. cell+cells-1
    Index end() const { return Index(cell) + cells; }
  };
  // From the pool: the lists of a pass reach tens of MB at the body's level - 1,
  // and on the heap they would stay resident (the heap is not trimmed)
  // beneath the next pass's peak; in the pool their pages go to the meshes.
  FillLater<Entry> entries;  // increasing cell, runs disjoint
  FillLater<std::int32_t> tri;

  // Reads the lists of increasing cells, from `first` on (one reader per
  // chunk of a pass).
  class Reader {
  public:
    Reader(const TriangleLists& l, Index first);
    // Cell c's list, if its run has one; c must not decrease between calls.
    bool find(Index c, std::span<const std::int32_t>& out);

  private:
    const TriangleLists& l_;
    std::size_t e_;
  };

  // What one chunk of a pass found: its cells' entries (start relative to
  // its own tri), in increasing cell order.
  struct Part {
    std::vector<Entry> entries;
    std::vector<std::int32_t> tri;
    // Cell c's list: the triangles appended since tri held `start`.
    void add(Index c, Index start) {
      entries.push_back({std::int32_t(c), std::uint32_t(start), std::int32_t(Index(tri.size()) - start), 1});
    }
  };
  // The lists of a pass, from its chunks' parts in chunk order.
  static TriangleLists join(std::vector<Part>& parts);

  // Cells of m about to split (`split`) below `level` - 1 that have no list
  // (the balance's, which no query saw) get theirs from the tree now: one
  // tree walk per parent instead of one per child next pass.
  void add_missing(const Mesh& m, std::span<const std::uint8_t> split, const BodyIndex& index, int level,
                   Index chunk);

  // The lists of the cells after a split: the children of a split cell with
  // a list inherit it, as one run (an unsplit cell is no candidate next
  // pass). Only lists of single cells (join, add_missing) are split so.
  TriangleLists to_children(std::span<const std::uint8_t> split, const SplitMap& map) &&;
};

}  // namespace immerse
