#include "refine/interfaces.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <tuple>

#include "refine/split_tables.hpp"

namespace immerse {

std::vector<std::uint8_t> boundary_face_bits(const Mesh& m) {
  std::vector<std::uint8_t> bits(m.num_cells(), 0);
  for (std::size_t i = 0; i < m.boundary.size(); ++i)
    bits[m.boundary.cell[i]] |= std::uint8_t(1u << m.boundary.face[i]);
  return bits;
}

namespace {

// The paper's interface node list of unmatched face u if all its hanging
// nodes exist (edge midpoints, and a quad's centre); returns the number of
// corners (3 or 4), or 0 when a hanging node is missing.
int hanging_nodes(const Mesh& m, const FaceMatch& fm, const Midpoints& mids, Index u, Index nodes[9]) {
  const CellFace cf = fm.unmatched[u];
  const int n = face_nodes(m, cf_cell(cf), cf_face(cf), nodes);
  for (int k = 0; k < n; ++k) {
    const auto& e = n == 3 ? kTriHanging[k] : kQuadHanging[k];
    nodes[n + k] = mids.edge.find(edge_key(nodes[e[0] - 1], nodes[e[1] - 1]));
    if (nodes[n + k] < 0) return 0;
  }
  if (n == 4 && (nodes[8] = mids.quad.find(quad_key(nodes))) < 0) return 0;
  return n;
}

// The key of child face s (T1..T4 / Q1..Q4) of an interface node list.
FaceKey child_key(const Index nodes[9], int n, int s) {
  Index sn[4];
  for (int k = 0; k < n; ++k) sn[k] = nodes[(n == 3 ? kTriSlaves[s][k] : kQuadSlaves[s][k]) - 1];
  return make_face_key(sn, n);
}

struct ChildQuery {
  FaceKey key;
  Index candidate;  // index into the candidate list
  int slot;         // 0..3
  bool operator<(const ChildQuery& o) const { return key < o.key; }
};

}  // namespace

Interfaces find_interfaces(const Mesh& m, const FaceMatch& fm, const Midpoints& mids,
                           std::vector<CellFace>* open) {
  const std::vector<std::uint8_t> bbits = boundary_face_bits(m);
  const Index nu = Index(fm.unmatched.size());
  auto is_boundary = [&](Index u) {
    const CellFace cf = fm.unmatched[u];
    return (bbits[cf_cell(cf)] >> cf_face(cf)) & 1;
  };

  // 1. Candidates: interior unmatched faces whose hanging nodes all exist,
  //    gathered per fixed chunk (so the result does not depend on threads).
  struct Candidate {
    Index u;
    int n;
    Index nodes[9];
  };
  constexpr Index kChunk = 1 << 14;
  const Index nchunks = (nu + kChunk - 1) / kChunk;
  std::vector<std::vector<Candidate>> parts(nchunks);
  tbb::parallel_for(Index(0), nchunks, [&](Index k) {
    Candidate c;
    for (Index j = k * kChunk; j < std::min(nu, (k + 1) * kChunk); ++j) {
      const Index u = fm.by_cell[j];
      if (!is_boundary(u) && (c.n = hanging_nodes(m, fm, mids, u, c.nodes)) > 0) {
        c.u = u;
        parts[k].push_back(c);
      }
    }
  });
  std::vector<Candidate> cand;
  {
    std::size_t total = 0;
    for (const auto& p : parts) total += p.size();
    cand.reserve(total);
    for (auto& p : parts) {
      cand.insert(cand.end(), p.begin(), p.end());
      p = {};
    }
  }
  const Index nc = Index(cand.size());

  // 2. Their child faces, found among the unmatched faces by a sort and a
  //    merge with the (already sorted) unmatched keys: no random lookups.
  std::vector<ChildQuery> q(4 * nc);
  tbb::parallel_for(Index(0), nc, [&](Index i) {
    for (int s = 0; s < 4; ++s) q[4 * i + s] = {child_key(cand[i].nodes, cand[i].n, s), i, s};
  });
  tbb::parallel_sort(q.begin(), q.end());
  std::vector<Index> slave(4 * nc, -1);  // position in fm.unmatched
  {
    std::size_t a = 0;
    for (const ChildQuery& x : q) {
      while (a < fm.unmatched_key.size() && fm.unmatched_key[a] < x.key) ++a;
      if (a < fm.unmatched_key.size() && fm.unmatched_key[a] == x.key) slave[4 * x.candidate + x.slot] = Index(a);
    }
  }
  q = {};

  // 3. A candidate is a master when all four child faces exist one level
  //    finer. Otherwise its edges were split by other neighbours and it is
  //    itself a slave (or, without balance, next to cells two levels finer).
  std::vector<Index> masters;
  for (Index i = 0; i < nc; ++i) {
    const int lm = m.level[cf_cell(fm.unmatched[cand[i].u])];
    bool ok = true;
    for (int s = 0; s < 4 && ok; ++s) {
      const Index u = slave[4 * i + s];
      ok = u >= 0 && m.level[cf_cell(fm.unmatched[u])] == lm + 1;
    }
    if (ok) masters.push_back(i);
  }
  // Candidates come in cell order, so the rows are in the order of the
  // master cells.

  // Rows: each master knows its row from a prefix count per kind, so the
  // tables are sized once and filled in parallel.
  std::vector<Index> row(masters.size());
  Index ntri = 0, nquad = 0;
  for (std::size_t r = 0; r < masters.size(); ++r) row[r] = cand[masters[r]].n == 3 ? ntri++ : nquad++;
  Interfaces out;
  for (auto [t, n, k] : {std::tuple{&out.tri4tri, ntri, 6}, std::tuple{&out.quad4quad, nquad, 9}}) {
    t->master.resize(2 * n);
    t->nodes.resize(k * n);
    t->slaves.resize(8 * n);
  }
  std::vector<std::uint8_t> used(nu, 0);
  tbb::parallel_for(std::size_t(0), masters.size(), [&](std::size_t r) {
    const Index i = masters[r];
    const Candidate& c = cand[i];
    InterfaceTable& t = c.n == 3 ? out.tri4tri : out.quad4quad;
    const int k = c.n == 3 ? 6 : 9;
    const Index w = row[r];
    const CellFace cf = fm.unmatched[c.u];
    t.master[2 * w] = cf_cell(cf);
    t.master[2 * w + 1] = cf_face(cf);
    std::copy(c.nodes, c.nodes + k, t.nodes.begin() + k * w);
    // Counted atomically: a face claimed twice (a bug) is reported as open.
    std::atomic_ref<std::uint8_t>(used[c.u]).fetch_add(1, std::memory_order_relaxed);
    for (int s = 0; s < 4; ++s) {
      const Index u = slave[4 * i + s];
      t.slaves[8 * w + 2 * s] = cf_cell(fm.unmatched[u]);
      t.slaves[8 * w + 2 * s + 1] = cf_face(fm.unmatched[u]);
      std::atomic_ref<std::uint8_t>(used[u]).fetch_add(1, std::memory_order_relaxed);
    }
  });
  if (open) {
    open->clear();
    for (Index u = 0; u < nu; ++u)
      if (!is_boundary(u) && used[u] != 1) open->push_back(fm.unmatched[u]);
    std::sort(open->begin(), open->end());
  }
  return out;
}

}  // namespace immerse
