// Tri4Tri and Quad4Quad hanging-face interfaces, found by topology.
//
// A master is a face of a cell at level l whose neighbour across it has been
// split once more: the face's edges have midpoints (and a quad face a
// centre) in the midpoint maps, and the four child faces built from them with
// the paper's T1..T4 / Q1..Q4 lists are faces of level-(l+1) cells.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "mesh/face_match.hpp"
#include "mesh/mesh.hpp"
#include "refine/midpoints.hpp"

namespace immerse {

// Flat tables, one row per interface:
//   master [n] (cell, local face); nodes [n][K] (paper order);
//   slaves [n][S] (cell, local face), in the paper's child-face order.
// Tri4Tri: K = 6, S = 4; Quad4Quad: K = 9, S = 4; Quad2Quad (in-plane mode):
// K = 6, S = 2. Files store (cell, face) as pairs, and every id in int64
// (docs/format.md).
// Node ids of the rows: 32 bits, like the mesh's connectivity (a partition
// holds fewer than 2^31 nodes). A (cell, face) is packed as pack_cf gives it,
// cell * 8 + face, in 32 bits: a partition holds fewer than 2^29 cells
// (check_partition_cells: 2^27 with the balance, kMaxConnectivity / 8
// without). A Quad4Quad row is 14 words, not the 19 of pairs.
using RowId = std::int32_t;
using RowFace = std::uint32_t;

struct InterfaceTable {
  int nodes_per_row = 6;
  int slaves_per_row = 4;
  FillLater<RowFace> master;  // FillLater: the passes that size the tables write every row
  FillLater<RowId> nodes;
  FillLater<RowFace> slaves;
  std::size_t size() const { return master.size(); }
  CellFace master_cf(std::size_t i) const { return master[i]; }
  Index master_cell(std::size_t i) const { return cf_cell(master[i]); }
  int master_face(std::size_t i) const { return cf_face(master[i]); }
  CellFace slave_cf(std::size_t i, int s) const { return slaves[slaves_per_row * i + s]; }
  Index slave_cell(std::size_t i, int s) const { return cf_cell(slave_cf(i, s)); }
  int slave_face(std::size_t i, int s) const { return cf_face(slave_cf(i, s)); }
  void set_master(std::size_t i, CellFace cf) { master[i] = RowFace(cf); }
  void set_slave(std::size_t i, int s, CellFace cf) { slaves[slaves_per_row * i + s] = RowFace(cf); }
  // Rows for n interfaces, their entries left to the caller to write.
  void resize(std::size_t n) {
    master.resize(n);
    nodes.resize(std::size_t(nodes_per_row) * n);
    slaves.resize(std::size_t(slaves_per_row) * n);
  }
};

struct Interfaces {
  InterfaceTable tri4tri{6, 4, {}, {}, {}};
  InterfaceTable quad4quad{9, 4, {}, {}, {}};
  InterfaceTable quad2quad{6, 2, {}, {}, {}};
  // The three tables, for passes that treat them alike.
  std::array<const InterfaceTable*, 3> all() const { return {&tri4tri, &quad4quad, &quad2quad}; }
  std::size_t size() const { return tri4tri.size() + quad4quad.size() + quad2quad.size(); }
  // The table of an InterfaceKind (kTri4, kQuad4, kQuad2).
  InterfaceTable& table(int kind) { return kind == 1 ? tri4tri : kind == 2 ? quad4quad : quad2quad; }
  const InterfaceTable& table(int kind) const {
    return kind == 1 ? tri4tri : kind == 2 ? quad4quad : quad2quad;
  }
};

// Interface kinds, as data: corners, hanging nodes, slaves and their nodes.
// The kind numbers the Interfaces table (kind - 1 in all()).
enum InterfaceKind { kNone = 0, kTri4 = 1, kQuad4 = 2, kQuad2 = 3 };
struct KindDef {
  int corners, nodes, slaves;
  const std::int8_t* slave_nodes;  // [slaves][corners], 1-based
  // Nodes corners .. corners+edge_nodes-1 halve the master's edges
  // hanging_edges[k] ([edge_nodes][2], 1-based corners); a Quad4Quad's
  // last node is its centre.
  int edge_nodes;
  const std::int8_t* hanging_edges;
};
const KindDef& kind_def(int kind);

// With the balance, every node a later split or a polyMesh looks up by key
// is a hanging node of a master face (docs/architecture.md, "Hanging nodes
// live in the interface rows"): the midpoint maps, rebuilt from the rows.
Midpoints midpoints_of_masters(const Interfaces& ifs);

// The interface node list (paper order) of a master face with corners fn[n],
// if its hanging nodes exist in `mids`: Tri4Tri / Quad4Quad (every edge split,
// and a quad's centre), or Quad2Quad (exactly two opposite edges split; the
// corners are rotated so that these are (1,2) and (3,4)). Returns the kind,
// kNone when nodes are missing.
int master_nodes(const Index fn[4], int n, const Midpoints& mids, Index nodes[9]);

// A master face's hanging nodes, however found: the node on its edge
// (k, k+1) and at its centre, -1 where there is none.
struct HangingNodes {
  Index mid[4] = {-1, -1, -1, -1};
  Index centre = -1;
};
// The same node list from hanging nodes already known.
int master_layout(const Index fn[4], int n, const HangingNodes& h, Index nodes[9]);

// The key of child face s (paper order) of an interface node list.
FaceKey slave_key(const Index nodes[9], int kind, int s);

// Per cell, a bit per local face that is a boundary face.
std::vector<std::uint8_t> boundary_face_bits(const Mesh& m);

// Builds the interfaces of `m`. Every unmatched face must be a boundary face,
// a master or a slave; the ones that are none of these are returned in
// `open` (empty for a valid mesh).
Interfaces find_interfaces(const Mesh& m, const FaceMatch& fm, const Midpoints& mids,
                           std::vector<CellFace>* open);

}  // namespace immerse
