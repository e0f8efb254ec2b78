// The mesh as flat arrays (structure of arrays). No per-cell objects, no
// pointers: every pass is a loop over these arrays and can run per partition.
//
// Cells descending from the same input cell stay contiguous (a split replaces
// a cell by its children in place), so each `root` value is one run of cells
// and a partition by root is a partition by ranges.
#pragma once
#include <climits>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/default_init.hpp"
#include "mesh/cell_shapes.hpp"

namespace immerse {

using Index = std::int64_t;
// Node ids in cell connectivity: 32 bits, half the memory and bandwidth of
// the largest array. A partition holds at most kMaxNodes nodes (2.1e9, about
// 1.5e9 hexahedra): the many-machine runs partition far below that.
using NodeId = std::int32_t;
inline constexpr Index kMaxNodes = Index(INT32_MAX);
// Offsets into the connectivity: 32 bits too, so a partition holds at most
// kMaxConnectivity corner entries, a eighth of it in hexahedra (536 million).
using Offset = std::uint32_t;
inline constexpr Index kMaxConnectivity = Index(UINT32_MAX);

// A named group of boundary faces (a Gmsh physical surface, or one side of
// the built-in box).
struct Patch {
  std::int32_t tag;
  std::string name;
};

// Boundary faces are stored by their owner: (cell, local face) and a tag.
// The face's nodes are the owner's, in the owner's local face order.
struct Boundary {
  std::vector<Index> cell;        // #faces, owning cell
  std::vector<std::int8_t> face;  // #faces, local face in the owner
  std::vector<std::int32_t> tag;  // #faces, physical tag (Patch::tag)
  std::size_t size() const { return cell.size(); }
};

struct Mesh {
  // The large arrays are FillLater: the passes that grow them write every
  // new element in parallel, so resize() does no serial zeroing first.
  FillLater<double> xyz;              // #nodes*3, x0 y0 z0 x1 ...
  FillLater<CellType> type;           // #cells
  FillLater<Offset> offsets{0};       // #cells+1, into `nodes`
  FillLater<NodeId> nodes;            // concatenated corners, Gmsh/CGNS order
  FillLater<std::int8_t> level;       // #cells, 0 = input cell
  // #cells, the input cell it descends from, by its number (0-based): 32
  // bits, as the connectivity. Its element tag, which may need 64, is
  // kept once per input cell (Gmsh's tags; the built-in box numbers from 0).
  FillLater<std::int32_t> root;
  FillLater<Index> input_tag;         // #input cells
  Boundary boundary;
  std::vector<Patch> patches;

  Index num_nodes() const { return Index(xyz.size() / 3); }
  Index num_cells() const { return Index(type.size()); }
  std::span<const NodeId> cell_nodes(Index c) const {
    return {nodes.data() + offsets[c], std::size_t(offsets[c + 1] - offsets[c])};
  }
  const double* point(Index n) const { return xyz.data() + 3 * n; }
  // The element tag of the input cell that cell c descends from.
  Index root_tag(Index c) const { return input_tag[root[c]]; }

  // Adds an input cell (its own root) with element tag `tag`.
  void add_cell(CellType t, std::span<const Index> corners, std::int8_t lev, Index tag) {
    type.push_back(t);
    nodes.insert(nodes.end(), corners.begin(), corners.end());
    offsets.push_back(Offset(nodes.size()));  // readers check kMaxConnectivity first
    level.push_back(lev);
    root.push_back(std::int32_t(input_tag.size()));  // readers check kMaxNodes-sized counts first
    input_tag.push_back(tag);
  }
  Index add_node(double x, double y, double z) {
    xyz.push_back(x);
    xyz.push_back(y);
    xyz.push_back(z);
    return num_nodes() - 1;
  }
};

// The nodes of local face f of cell c, in the owner's (outward) order.
// Returns the number of nodes (3 or 4).
inline int face_nodes(const Mesh& m, Index c, int f, Index out[4]) {
  const FaceDef& fd = shape(m.type[c]).face[f];
  const NodeId* cn = m.nodes.data() + m.offsets[c];
  for (int k = 0; k < fd.n; ++k) out[k] = cn[fd.v[k]];
  return fd.n;
}

}  // namespace immerse
