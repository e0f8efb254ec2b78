#include "refine/interfaces.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <atomic>
#include <functional>

#include "refine/split_tables.hpp"

namespace immerse {

std::vector<std::uint8_t> boundary_face_bits(const Mesh& m) {
  std::vector<std::uint8_t> bits(m.num_cells(), 0);
  for (std::size_t i = 0; i < m.boundary.size(); ++i)
    bits[m.boundary.cell[i]] |= std::uint8_t(1u << m.boundary.face[i]);
  return bits;
}

const KindDef& kind_def(int k) {
  static const KindDef defs[4] = {{0, 0, 0, nullptr, 0, nullptr},
                                  {3, 6, 4, &kTriSlaves[0][0], 3, &kTriHanging[0][0]},
                                  {4, 9, 4, &kQuadSlaves[0][0], 4, &kQuadHanging[0][0]},
                                  {4, 6, 2, &kQuad2Slaves[0][0], 2, &kQuad2Hanging[0][0]}};
  return defs[k];
}

Midpoints midpoints_of_masters(const Interfaces& ifs) {
  Midpoints mids;
  std::size_t claims = 0;
  for (int kind = kTri4; kind <= kQuad2; ++kind) claims += ifs.table(kind).size() * std::size_t(kind_def(kind).edge_nodes);
  // An edge is on two masters or more where a coarse region's surface
  // folds or other coarse cells meet it: the claims bound its keys, about
  // half of them are distinct.
  mids.edge.reserve(claims / 2, claims);
  mids.quad.reserve(ifs.quad4quad.size(), ifs.quad4quad.size());
  // Rows that name the same edge name the same node on it: each stores it.
  std::atomic<bool> differ{false};
  for (int kind = kTri4; kind <= kQuad2; ++kind) {
    const KindDef& d = kind_def(kind);
    const InterfaceTable& t = ifs.table(kind);
    const std::size_t added = tbb::parallel_reduce(
        tbb::blocked_range<std::size_t>(0, t.size()), std::size_t(0),
        [&](const tbb::blocked_range<std::size_t>& range, std::size_t added) {
          bool same = true;
          for (std::size_t i = range.begin(); i < range.end(); ++i) {
            const RowId* r = t.nodes.data() + std::size_t(t.nodes_per_row) * i;
            for (int k = 0; k < d.edge_nodes; ++k)
              same &= mids.edge.put_same(edge_key(r[d.hanging_edges[2 * k] - 1], r[d.hanging_edges[2 * k + 1] - 1]),
                                         r[d.corners + k], added);
          }
          if (!same) differ.store(true, std::memory_order_relaxed);
          return added;
        },
        std::plus<std::size_t>());
    mids.edge.claimed(added);
  }
  IMMERSE_VERIFY(!differ.load(), "two interface rows name different hanging nodes on one edge");
  // A face centre is the centre of one master alone: claimed and written at once.
  const InterfaceTable& quads = ifs.quad4quad;
  const std::size_t added = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, quads.size()), std::size_t(0),
      [&](const tbb::blocked_range<std::size_t>& range, std::size_t added) {
        for (std::size_t i = range.begin(); i < range.end(); ++i) {
          const RowId* r = quads.nodes.data() + std::size_t(quads.nodes_per_row) * i;
          const Index corners[4] = {r[0], r[1], r[2], r[3]};
          mids.quad.set_at(mids.quad.claim(quad_key(corners), std::int64_t(i), added), r[8]);
        }
        return added;
      },
      std::plus<std::size_t>());
  mids.quad.claimed(added);
  return mids;
}

int master_nodes(const Index fn[4], int n, const Midpoints& mids, Index nodes[9]) {
  for (int k = 0; k < n; ++k) mids.edge.prefetch(edge_key(fn[k], fn[(k + 1) % n]));
  if (n == 4) mids.quad.prefetch(quad_key(fn));
  HangingNodes h;
  for (int k = 0; k < n; ++k) h.mid[k] = mids.edge.find(edge_key(fn[k], fn[(k + 1) % n]));  // edge (k, k+1)
  h.centre = n == 4 ? mids.quad.find(quad_key(fn)) : -1;
  return master_layout(fn, n, h, nodes);
}

int master_layout(const Index fn[4], int n, const HangingNodes& h, Index nodes[9]) {
  const Index* mid = h.mid;
  int split = 0;
  for (int k = 0; k < n; ++k) split += mid[k] >= 0;
  // The midpoint of the face's edge between corners i and j (1-based): the
  // hanging-node tables name edges of the face, found above.
  auto edge_mid = [&](int i, int j) { return mid[j % n == i - 1 ? j - 1 : i - 1]; };
  if (n == 3) {
    if (split < 3) return kNone;
    std::copy(fn, fn + 3, nodes);
    for (int k = 0; k < 3; ++k) nodes[3 + k] = edge_mid(kTriHanging[k][0], kTriHanging[k][1]);
    return kTri4;
  }
  if (split == 4) {
    std::copy(fn, fn + 4, nodes);
    for (int k = 0; k < 4; ++k) nodes[4 + k] = edge_mid(kQuadHanging[k][0], kQuadHanging[k][1]);
    if ((nodes[8] = h.centre) < 0) return kNone;
    return kQuad4;
  }
  if (split == 2 && mid[0] >= 0 && mid[2] >= 0) {
    std::copy(fn, fn + 4, nodes);
    nodes[4] = mid[0];
    nodes[5] = mid[2];
    return kQuad2;
  }
  if (split == 2 && mid[1] >= 0 && mid[3] >= 0) {
    for (int k = 0; k < 4; ++k) nodes[k] = fn[(k + 1) % 4];
    nodes[4] = mid[1];
    nodes[5] = mid[3];
    return kQuad2;
  }
  return kNone;
}

FaceKey slave_key(const Index nodes[9], int kind, int s) {
  const KindDef& d = kind_def(kind);
  Index sn[4];
  for (int k = 0; k < d.corners; ++k) sn[k] = nodes[d.slave_nodes[s * d.corners + k] - 1];
  return make_face_key(sn, d.corners);
}

namespace {

// The interface node list of unmatched face u if its hanging nodes exist.
int hanging_nodes(const Mesh& m, const FaceMatch& fm, const Midpoints& mids, Index u, Index nodes[9]) {
  const CellFace cf = fm.unmatched[u];
  Index fn[4];
  const int n = face_nodes(m, cf_cell(cf), cf_face(cf), fn);
  return master_nodes(fn, n, mids, nodes);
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
    int kind;
    Index nodes[9];
  };
  constexpr Index kChunk = 1 << 14;
  const Index nchunks = (nu + kChunk - 1) / kChunk;
  std::vector<std::vector<Candidate>> parts(nchunks);
  tbb::parallel_for(Index(0), nchunks, [&](Index k) {
    Candidate c;
    for (Index j = k * kChunk; j < std::min(nu, (k + 1) * kChunk); ++j) {
      const Index u = fm.by_cell[j];
      if (!is_boundary(u) && (c.kind = hanging_nodes(m, fm, mids, u, c.nodes)) != kNone) {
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
    const int ns = kind_def(cand[i].kind).slaves;
    for (int s = 0; s < 4; ++s)
      q[4 * i + s] = {s < ns ? slave_key(cand[i].nodes, cand[i].kind, s) : FaceKey{~0ull, ~0ull}, i, s};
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
    for (int s = 0; s < kind_def(cand[i].kind).slaves && ok; ++s) {
      const Index u = slave[4 * i + s];
      ok = u >= 0 && m.level[cf_cell(fm.unmatched[u])] == lm + 1;
    }
    if (ok) masters.push_back(i);
  }
  // Candidates come in cell order, so the rows are in the order of the
  // master cells.

  // Rows: each master knows its row from a prefix count per kind, so the
  // tables are sized once and filled in parallel.
  Interfaces out;
  InterfaceTable* table[4] = {nullptr, &out.tri4tri, &out.quad4quad, &out.quad2quad};
  std::vector<Index> row(masters.size());
  Index count[4] = {0, 0, 0, 0};
  for (std::size_t r = 0; r < masters.size(); ++r) row[r] = count[cand[masters[r]].kind]++;
  for (int k = 1; k < 4; ++k) table[k]->resize(std::size_t(count[k]));
  std::vector<std::uint8_t> used(nu, 0);
  tbb::parallel_for(std::size_t(0), masters.size(), [&](std::size_t r) {
    const Index i = masters[r];
    const Candidate& c = cand[i];
    InterfaceTable& t = *table[c.kind];
    const int k = t.nodes_per_row, ns = t.slaves_per_row;
    const Index w = row[r];
    const CellFace cf = fm.unmatched[c.u];
    t.set_master(std::size_t(w), cf);
    std::copy(c.nodes, c.nodes + k, t.nodes.begin() + k * w);
    // Counted atomically: a face claimed twice (a bug) is reported as open.
    std::atomic_ref<std::uint8_t>(used[c.u]).fetch_add(1, std::memory_order_relaxed);
    for (int s = 0; s < ns; ++s) {
      const Index u = slave[4 * i + s];
      t.set_slave(std::size_t(w), s, fm.unmatched[u]);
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
