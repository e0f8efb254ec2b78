#include "refine/interfaces.hpp"

#include <algorithm>
#include <unordered_map>

#include "mesh/face_key.hpp"
#include "refine/split_tables.hpp"

namespace immerse {

std::vector<std::uint8_t> boundary_face_bits(const Mesh& m) {
  std::vector<std::uint8_t> bits(m.num_cells(), 0);
  for (std::size_t i = 0; i < m.boundary.size(); ++i)
    bits[m.boundary.cell[i]] |= std::uint8_t(1u << m.boundary.face[i]);
  return bits;
}

namespace {

// Unmatched faces by their sorted corner ids, for finding slaves.
struct FaceIndex {
  std::unordered_map<FaceKey, CellFace, FaceKeyHash> map;
  CellFace find(const Index* n, int k) const {
    auto it = map.find(make_face_key(n, k));
    return it == map.end() ? -1 : it->second;
  }
};

}  // namespace

Interfaces find_interfaces(const Mesh& m, const FaceMatch& fm, const Midpoints& mids,
                           std::vector<CellFace>* open) {
  const std::vector<std::uint8_t> bbits = boundary_face_bits(m);
  // Unmatched interior faces only: boundary faces are neither master nor slave.
  std::vector<CellFace> inner;
  inner.reserve(fm.unmatched.size());
  for (CellFace cf : fm.unmatched)
    if (!(bbits[cf_cell(cf)] >> cf_face(cf) & 1)) inner.push_back(cf);

  FaceIndex index;
  index.map.reserve(inner.size());
  Index fn[4];
  for (CellFace cf : inner) {
    const int n = face_nodes(m, cf_cell(cf), cf_face(cf), fn);
    index.map.emplace(make_face_key(fn, n), cf);
  }

  Interfaces out;
  std::vector<CellFace> used;  // faces accounted for as master or slave
  for (CellFace cf : inner) {
    const Index c = cf_cell(cf);
    const int n = face_nodes(m, c, cf_face(cf), fn);
    // Interface node list in the paper's numbering: corners, then hanging nodes.
    Index nodes[9];
    std::copy(fn, fn + n, nodes);
    bool hanging = true;
    const int nh = n == 3 ? 3 : 4;
    for (int k = 0; k < nh && hanging; ++k) {
      const auto& e = n == 3 ? kTriHanging[k] : kQuadHanging[k];
      nodes[n + k] = mids.edge.find(edge_key(fn[e[0] - 1], fn[e[1] - 1]));
      hanging = nodes[n + k] >= 0;
    }
    if (hanging && n == 4) {
      nodes[8] = mids.quad.find(quad_key(fn));
      hanging = nodes[8] >= 0;
    }
    if (!hanging) continue;
    CellFace slaves[4];
    bool found = true;
    for (int s = 0; s < 4 && found; ++s) {
      Index sn[4];
      for (int k = 0; k < n; ++k) sn[k] = nodes[(n == 3 ? kTriSlaves[s][k] : kQuadSlaves[s][k]) - 1];
      slaves[s] = index.find(sn, n);
      found = slaves[s] >= 0 && m.level[cf_cell(slaves[s])] == m.level[c] + 1;
    }
    if (!found) continue;  // its edges were split by other neighbours: a slave itself
    InterfaceTable& t = n == 3 ? out.tri4tri : out.quad4quad;
    t.master.push_back(c);
    t.master.push_back(cf_face(cf));
    t.nodes.insert(t.nodes.end(), nodes, nodes + (n == 3 ? 6 : 9));
    used.push_back(cf);
    for (CellFace s : slaves) {
      t.slaves.push_back(cf_cell(s));
      t.slaves.push_back(cf_face(s));
      used.push_back(s);
    }
  }
  if (open) {
    open->clear();
    std::sort(used.begin(), used.end());
    std::set_difference(inner.begin(), inner.end(), used.begin(), used.end(),
                        std::back_inserter(*open));
  }
  return out;
}

}  // namespace immerse
