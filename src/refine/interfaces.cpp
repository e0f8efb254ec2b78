#include "refine/interfaces.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "refine/split_tables.hpp"

namespace immerse {

std::vector<std::uint8_t> boundary_face_bits(const Mesh& m) {
  std::vector<std::uint8_t> bits(m.num_cells(), 0);
  for (std::size_t i = 0; i < m.boundary.size(); ++i)
    bits[m.boundary.cell[i]] |= std::uint8_t(1u << m.boundary.face[i]);
  return bits;
}

namespace {

// If unmatched face u is a master, fills the paper's node list and the
// positions (in fm.unmatched) of its four slaves, and returns the number of
// corners (3 or 4); else returns 0.
int as_master(const Mesh& m, const FaceMatch& fm, const Midpoints& mids, Index u,
              Index nodes[9], Index slaves[4]) {
  const CellFace cf = fm.unmatched[u];
  const Index c = cf_cell(cf);
  const int n = face_nodes(m, c, cf_face(cf), nodes);
  for (int k = 0; k < n; ++k) {
    const auto& e = n == 3 ? kTriHanging[k] : kQuadHanging[k];
    nodes[n + k] = mids.edge.find(edge_key(nodes[e[0] - 1], nodes[e[1] - 1]));
    if (nodes[n + k] < 0) return 0;
  }
  if (n == 4 && (nodes[8] = mids.quad.find(quad_key(nodes))) < 0) return 0;
  for (int s = 0; s < 4; ++s) {
    Index sn[4];
    for (int k = 0; k < n; ++k) sn[k] = nodes[(n == 3 ? kTriSlaves[s][k] : kQuadSlaves[s][k]) - 1];
    slaves[s] = fm.find_unmatched(sn, n);
    // Missing child faces: the edges were split by other neighbours, and this
    // face is itself a slave (or, without balance, next to finer cells).
    if (slaves[s] < 0 || m.level[cf_cell(fm.unmatched[slaves[s]])] != m.level[c] + 1) return 0;
  }
  return n;
}

}  // namespace

Interfaces find_interfaces(const Mesh& m, const FaceMatch& fm, const Midpoints& mids,
                           std::vector<CellFace>* open) {
  const std::vector<std::uint8_t> bbits = boundary_face_bits(m);
  const Index nu = Index(fm.unmatched.size());
  auto is_boundary = [&](Index u) {
    const CellFace cf = fm.unmatched[u];
    return (bbits[cf_cell(cf)] >> cf_face(cf)) & 1;
  };

  // Pass 1 (parallel): which unmatched faces are masters, of which kind.
  // Pass 2 (serial, in face order): the rows, so the output does not depend
  // on the number of threads.
  std::vector<std::uint8_t> kind(nu, 0);  // 0 none, 3 tri master, 4 quad master
  tbb::parallel_for(tbb::blocked_range<Index>(0, nu, 1024), [&](const tbb::blocked_range<Index>& r) {
    Index nodes[9], slaves[4];
    for (Index u = r.begin(); u < r.end(); ++u)
      if (!is_boundary(u)) kind[u] = std::uint8_t(as_master(m, fm, mids, u, nodes, slaves));
  });

  Interfaces out;
  std::vector<std::uint8_t> used(nu, 0);
  Index nodes[9], slaves[4];
  // Masters in the order of their cells, for a file that reads naturally.
  std::vector<Index> masters;
  for (Index u = 0; u < nu; ++u)
    if (kind[u]) masters.push_back(u);
  std::sort(masters.begin(), masters.end(),
            [&](Index a, Index b) { return fm.unmatched[a] < fm.unmatched[b]; });
  for (Index u : masters) {
    const int n = as_master(m, fm, mids, u, nodes, slaves);
    InterfaceTable& t = n == 3 ? out.tri4tri : out.quad4quad;
    const CellFace cf = fm.unmatched[u];
    t.master.push_back(cf_cell(cf));
    t.master.push_back(cf_face(cf));
    t.nodes.insert(t.nodes.end(), nodes, nodes + (n == 3 ? 6 : 9));
    used[u] = 1;
    for (Index s : slaves) {
      t.slaves.push_back(cf_cell(fm.unmatched[s]));
      t.slaves.push_back(cf_face(fm.unmatched[s]));
      ++used[s];
    }
  }
  if (open) {
    open->clear();
    for (Index u = 0; u < nu; ++u)
      if (!is_boundary(u) && used[u] != 1) open->push_back(fm.unmatched[u]);
    std::sort(open->begin(), open->end());
  }
  return out;
}

}  // namespace immerse
