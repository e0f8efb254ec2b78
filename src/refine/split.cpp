#include "refine/split.hpp"

#include "core/error.hpp"
#include "refine/split_faces.hpp"
#include "refine/split_tables.hpp"

namespace immerse {

namespace {

// Fills loc[0..local_nodes) with the global ids of the parent's local nodes,
// creating the new ones that do not exist yet (appended to xyz).
void local_nodes(const Mesh& m, Index c, const SplitDef& d, std::vector<double>& xyz, Midpoints& mids,
                 Index loc[27]) {
  const ShapeDef& s = shape(m.type[c]);
  auto cn = m.cell_nodes(c);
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
        for (int dd = 0; dd < 3; ++dd) p[dd] += xyz[3 * from[i] + dd];
      id = Index(xyz.size() / 3);
      for (double v : p) xyz.push_back(v / nfrom);
      if (map) map->insert(key, id);
    }
    loc[s.corners + k] = id;
  }
}

// Corners of all children of a parent of each type.
int child_corners(const SplitDef& d) {
  int n = 0;
  for (int c = 0; c < d.children; ++c) n += shape(d.child[c].type).corners;
  return n;
}

}  // namespace

Mesh split_cells(Mesh m, std::span<const std::uint8_t> flag, Midpoints& mids, SplitMap* map, SplitKind kind) {
  const auto& splits = split_tables(kind);
  const Index nc = m.num_cells();
  std::vector<Index> first(nc + 1, 0);
  Index nflag = 0, ncorners = 0;
  for (Index c = 0; c < nc; ++c) {
    const bool f = flag[c] != 0;
    const int t = static_cast<int>(m.type[c]);
    IMMERSE_VERIFY(!f || splits[t].children > 0, "a cell of a type this split kind cannot refine was flagged");
    first[c + 1] = first[c] + (f ? splits[t].children : 1);
    ncorners += f ? child_corners(splits[t]) : m.offsets[c + 1] - m.offsets[c];
    nflag += f;
  }
  Mesh out;
  out.patches = std::move(m.patches);
  std::vector<double>& xyz = m.xyz;  // grows in place; moved to out at the end
  xyz.reserve(xyz.size() + 3 * std::size_t(nflag) * 12);
  const Index nout = first[nc];
  out.type.resize(nout);
  out.level.resize(nout);
  out.root.resize(nout);
  out.offsets.resize(nout + 1);
  out.nodes.resize(ncorners);

  Index loc[27];
  Index at = 0;  // write position in out.nodes
  out.offsets[0] = 0;
  for (Index c = 0; c < nc; ++c) {
    Index o = first[c];
    if (!flag[c]) {
      auto cn = m.cell_nodes(c);
      std::copy(cn.begin(), cn.end(), out.nodes.begin() + at);
      at += Index(cn.size());
      out.type[o] = m.type[c];
      out.level[o] = m.level[c];
      out.root[o] = m.root[c];
      out.offsets[o + 1] = at;
      continue;
    }
    IMMERSE_VERIFY(m.level[c] < 127, "refinement level overflow");
    const SplitDef& d = split_def(m.type[c], kind);
    local_nodes(m, c, d, xyz, mids, loc);
    for (int k = 0; k < d.children; ++k, ++o) {
      const ChildDef& ch = d.child[k];
      const int nn = shape(ch.type).corners;
      for (int i = 0; i < nn; ++i) out.nodes[at++] = loc[ch.n[i] - 1];
      out.type[o] = ch.type;
      out.level[o] = std::int8_t(m.level[c] + 1);
      out.root[o] = m.root[c];
      out.offsets[o + 1] = at;
    }
  }
  out.xyz = std::move(xyz);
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
    const SplitDef& d = splits[t];
    const ChildFaceTable& cfp = child_face_parent(kind);
    for (int k = 0; k < d.children; ++k)
      for (int f = 0; f < shape(d.child[k].type).faces; ++f)
        if (cfp[t][k][f] == b.face[i]) {
          nb.cell.push_back(first[c] + k);
          nb.face.push_back(std::int8_t(f));
          nb.tag.push_back(b.tag[i]);
        }
  }
  if (map) map->first = std::move(first);
  return out;
}

}  // namespace immerse
