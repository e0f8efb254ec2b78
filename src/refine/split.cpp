#include "refine/split.hpp"

#include "core/error.hpp"
#include "refine/split_faces.hpp"
#include "refine/split_tables.hpp"

namespace immerse {

int child_count(CellType t) { return split_def(t).children; }

namespace {

// Fills loc[0..local_nodes) with the global ids of the parent's local nodes,
// creating the new ones that do not exist yet.
void local_nodes(const Mesh& in, Mesh& out, Index c, Midpoints& mids, Index loc[27]) {
  const ShapeDef& s = shape(in.type[c]);
  const SplitDef& d = split_def(in.type[c]);
  auto cn = in.cell_nodes(c);
  for (int k = 0; k < s.corners; ++k) loc[k] = cn[k];
  for (int k = 0; k < d.new_nodes; ++k) {
    const NewNodeDef& nd = d.made[k];
    const int nfrom = nd.kind == NewNodeKind::Edge ? 2 : nd.kind == NewNodeKind::Face ? 4 : 8;
    Index from[8];
    for (int i = 0; i < nfrom; ++i) from[i] = cn[nd.from[i] - 1];
    KeyMap* map = nullptr;
    std::uint64_t key = 0;
    if (nd.kind == NewNodeKind::Edge) {
      map = &mids.edge;
      key = edge_key(from[0], from[1]);
    } else if (nd.kind == NewNodeKind::Face) {
      map = &mids.quad;
      key = quad_key(from);
    }
    Index id = map ? map->find(key) : -1;
    if (id < 0) {
      // The paper's formulas: the mean of the defining corners.
      double p[3] = {0, 0, 0};
      for (int i = 0; i < nfrom; ++i)
        for (int dd = 0; dd < 3; ++dd) p[dd] += in.xyz[3 * from[i] + dd];
      for (double& v : p) v /= nfrom;
      id = out.add_node(p[0], p[1], p[2]);
      if (map) map->insert(key, id);
    }
    loc[s.corners + k] = id;
  }
}

}  // namespace

Mesh split_cells(const Mesh& m, std::span<const std::uint8_t> flag, Midpoints& mids,
                 SplitMap* map) {
  const Index nc = m.num_cells();
  std::vector<Index> first(nc + 1, 0);
  Index nflag = 0;
  for (Index c = 0; c < nc; ++c) {
    const bool f = flag[c] != 0;
    first[c + 1] = first[c] + (f ? child_count(m.type[c]) : 1);
    nflag += f;
  }
  Mesh out;
  out.patches = m.patches;
  out.xyz = m.xyz;
  out.xyz.reserve(m.xyz.size() + 3 * std::size_t(nflag) * 10);
  out.type.reserve(first[nc]);
  out.level.reserve(first[nc]);
  out.root.reserve(first[nc]);
  out.offsets.reserve(first[nc] + 1);
  out.nodes.reserve(m.nodes.size() + std::size_t(nflag) * 60);

  Index loc[27];
  Index child[8];
  for (Index c = 0; c < nc; ++c) {
    if (!flag[c]) {
      out.add_cell(m.type[c], m.cell_nodes(c), m.level[c], m.root[c]);
      continue;
    }
    IMMERSE_VERIFY(m.level[c] < 127, "refinement level overflow");
    local_nodes(m, out, c, mids, loc);
    const SplitDef& d = split_def(m.type[c]);
    for (int k = 0; k < d.children; ++k) {
      const ChildDef& ch = d.child[k];
      const int nn = shape(ch.type).corners;
      for (int i = 0; i < nn; ++i) child[i] = loc[ch.n[i] - 1];
      out.add_cell(ch.type, {child, std::size_t(nn)}, std::int8_t(m.level[c] + 1), m.root[c]);
    }
  }
  IMMERSE_VERIFY(out.num_nodes() <= kMaxNodeId, "more nodes than 32-bit topology keys hold");

  // Boundary faces: an unsplit owner keeps its face; a split owner hands it to
  // the children faces that lie on it (child-face -> parent-face table).
  const Boundary& b = m.boundary;
  Boundary& nb = out.boundary;
  for (std::size_t i = 0; i < b.size(); ++i) {
    const Index c = b.cell[i];
    if (!flag[c]) {
      nb.cell.push_back(first[c]);
      nb.face.push_back(b.face[i]);
      nb.tag.push_back(b.tag[i]);
      continue;
    }
    const int t = static_cast<int>(m.type[c]);
    const SplitDef& d = kSplits[t];
    for (int k = 0; k < d.children; ++k)
      for (int f = 0; f < shape(d.child[k].type).faces; ++f)
        if (kChildFaceParent[t][k][f] == b.face[i]) {
          nb.cell.push_back(first[c] + k);
          nb.face.push_back(std::int8_t(f));
          nb.tag.push_back(b.tag[i]);
        }
  }
  if (map) map->first = std::move(first);
  return out;
}

}  // namespace immerse
