#include "refine/adjacency.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <array>
#include <bit>

#include "core/error.hpp"
#include "core/parallel_arrays.hpp"
#include "refine/split_faces.hpp"

namespace immerse {
namespace {

// Derived from the split tables: which child faces are inside the parent and
// which sibling face they meet, and which child faces cover each parent face.
struct SplitFaces {
  // sibling[t][k][f]: k'*8 + f' of the sibling face that child face (k,f)
  // meets inside the parent, or -1 when (k,f) lies on a parent face.
  std::array<std::array<std::array<std::int8_t, kMaxFaces>, 10>, kNumCellTypes> sibling{};
  // on_face[t][F]: the child faces (k*8 + f) that cover parent face F.
  std::array<std::array<std::array<std::int8_t, 4>, kMaxFaces>, kNumCellTypes> on_face{};
  std::array<std::array<std::int8_t, kMaxFaces>, kNumCellTypes> on_count{};
  // held[t][k][f]: the parent corners (bit i: local corner i) that child face
  // (k,f) on a parent face holds. On a split face each child holds its own
  // corners (one of a quadrilateral or triangle split in four, two of a
  // half), the middle triangle none, so a corner names the child: two cells
  // match their children across a face by a shared corner id, no face keys.
  std::array<std::array<std::array<std::uint8_t, kMaxFaces>, 10>, kNumCellTypes> held{};
  // Where a split cell's new nodes are read back, so that a new master
  // face's hanging nodes come from its neighbour's children, not from the
  // midpoint maps: edge_made[t][a][b] is the new node (0-based, as in
  // SplitDef::made) on the edge of corners a and b, face_made[t][F] the one
  // at the centre of face F (-1: none), and made_at[t][j] the child and the
  // place in it that hold new node j (child * 8 + place).
  std::array<std::array<std::array<std::int8_t, 8>, 8>, kNumCellTypes> edge_made{};
  std::array<std::array<std::int8_t, kMaxFaces>, kNumCellTypes> face_made{};
  std::array<std::array<std::int8_t, 19>, kNumCellTypes> made_at{};
  // corner_at[t][i]: the child and the place in it that hold parent corner
  // i (child * 8 + place), so that the update reads a split cell's corners
  // from its children and the old connectivity can go before it.
  std::array<std::array<std::int8_t, 8>, kNumCellTypes> corner_at{};
};

SplitFaces derive(SplitKind kind) {
  SplitFaces s;
  const ChildFaceTable& cfp = child_face_parent(kind);
  for (int t = 0; t < kNumCellTypes; ++t) {
    const SplitDef& d = split_tables(kind)[t];
    auto local = [&](int k, int f) {  // sorted parent-local nodes of child face (k,f)
      const ShapeDef& cs = shape(d.child[k].type);
      std::array<int, 4> v{99, 99, 99, 99};
      for (int i = 0; i < cs.face[f].n; ++i) v[i] = d.child[k].n[cs.face[f].v[i]];
      std::sort(v.begin(), v.end());
      return v;
    };
    for (int k = 0; k < 10; ++k) s.sibling[t][k].fill(-1);
    for (auto& row : s.edge_made[t]) row.fill(-1);
    s.face_made[t].fill(-1);
    s.made_at[t].fill(-1);
    s.corner_at[t].fill(-1);
    const ShapeDef& ps = shape(CellType(t));
    if (d.children == 0) continue;
    // The update reads an old cell's type from its first child.
    IMMERSE_VERIFY(d.child[0].type == CellType(t), "a split whose first child is not of its parent's type");
    for (int i = 0; i < ps.corners; ++i)
      for (int k = 0; k < d.children && s.corner_at[t][i] < 0; ++k)
        for (int j = 0; j < shape(d.child[k].type).corners; ++j)
          if (d.child[k].n[j] == i + 1) {
            s.corner_at[t][i] = std::int8_t(k * 8 + j);
            break;
          }
    for (int i = 0; i < ps.corners; ++i) IMMERSE_VERIFY(s.corner_at[t][i] >= 0, "a parent corner that no child holds");
    for (int j = 0; j < d.new_nodes; ++j) {
      const NewNodeDef& nd = d.made[j];
      if (nd.kind == NewNodeKind::Edge) {
        s.edge_made[t][nd.from[0] - 1][nd.from[1] - 1] = s.edge_made[t][nd.from[1] - 1][nd.from[0] - 1] = std::int8_t(j);
      } else if (nd.kind == NewNodeKind::Face) {
        for (int F = 0; F < ps.faces; ++F) {
          if (ps.face[F].n != 4) continue;
          int same = 0;
          for (int a = 0; a < 4; ++a)
            for (int b = 0; b < 4; ++b) same += ps.face[F].v[a] == nd.from[b] - 1;
          if (same == 4) s.face_made[t][F] = std::int8_t(j);
        }
      }
      for (int k = 0; k < d.children && s.made_at[t][j] < 0; ++k)
        for (int i = 0; i < shape(d.child[k].type).corners; ++i)
          if (d.child[k].n[i] == ps.corners + j + 1) {
            s.made_at[t][j] = std::int8_t(k * 8 + i);
            break;
          }
      IMMERSE_VERIFY(s.made_at[t][j] >= 0, "a new node that no child holds");
    }
    for (int k = 0; k < d.children; ++k)
      for (int f = 0; f < shape(d.child[k].type).faces; ++f) {
        const int F = cfp[t][k][f];
        if (F >= 0) {
          const ShapeDef& cs = shape(d.child[k].type);
          for (int i = 0; i < cs.face[f].n; ++i)
            if (const int p = d.child[k].n[cs.face[f].v[i]]; p <= shape(CellType(t)).corners) s.held[t][k][f] |= 1u << (p - 1);
          IMMERSE_VERIFY(s.on_count[t][F] < 4, "a parent face with more than four children");
          s.on_face[t][F][s.on_count[t][F]++] = std::int8_t(k * 8 + f);
          continue;
        }
        for (int k2 = 0; k2 < d.children; ++k2)
          for (int f2 = 0; f2 < shape(d.child[k2].type).faces; ++f2)
            if ((k2 != k || f2 != f) && cfp[t][k2][f2] < 0 && local(k2, f2) == local(k, f))
              s.sibling[t][k][f] = std::int8_t(k2 * 8 + f2);
        IMMERSE_VERIFY(s.sibling[t][k][f] >= 0, "an inner child face without a sibling");
      }
  }
  return s;
}

const SplitFaces& split_faces(SplitKind kind) {
  static const SplitFaces iso = derive(SplitKind::Isotropic);
  static const SplitFaces inplane = derive(SplitKind::InPlane);
  return kind == SplitKind::Isotropic ? iso : inplane;
}

}  // namespace

// Faces matched by their smallest node: every face is listed once under
// it (a bucket per node), and the faces of a bucket with equal keys are the
// pairs. No global sort: the buckets hold a few faces each.
Adjacency conforming_adjacency(const Mesh& m) {
  Adjacency a;
  const Index nc = m.num_cells(), nn = m.num_nodes();
  IMMERSE_VERIFY(nc <= Adjacency::kMaxCells, "more cells than 32-bit adjacency codes hold");
  a.code.resize(std::size_t(nc) * kMaxFaces);
  parallel_fill(a.code, AdjCode(Adjacency::kBoundary));
  Buckets<KeyedFace> by_node = bucket_records<KeyedFace>(std::size_t(nc), std::size_t(nn), [&](std::size_t c, auto&& emit) {
    for (int f = 0; f < shape(m.type[c]).faces; ++f) {
      Index fn[4];
      const FaceKey k = make_face_key(fn, face_nodes(m, Index(c), f, fn));
      emit(std::size_t(k.hi >> 32), KeyedFace{k, pack_cf(Index(c), f)});  // the key's high word: its smallest node
    }
  });
  std::atomic<bool> overused{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, by_node.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t n = r.begin(); n < r.end(); ++n) {
      const std::span<KeyedFace> faces = by_node[n];
      for (auto i = faces.begin(); i < faces.end();) {
        auto j = i + 1;
        while (j < faces.end() && j->key == i->key) ++j;
        if (j - i == 2) {
          a.code[std::size_t(cf_cell(i[0].cf)) * kMaxFaces + cf_face(i[0].cf)] = AdjCode(i[1].cf);
          a.code[std::size_t(cf_cell(i[1].cf)) * kMaxFaces + cf_face(i[1].cf)] = AdjCode(i[0].cf);
        } else if (j - i > 2) {
          overused.store(true, std::memory_order_relaxed);
        }
        i = j;
      }
    }
  });
  IMMERSE_VERIFY(!overused.load(), "a face is shared by more than two cells");
  return a;
}

Adjacency adjacency_of(const Mesh& m, const Interfaces& ifs) {
  Adjacency a = conforming_adjacency(m);  // interface faces come out as boundary: set below
  for (int kind = 1; kind < 4; ++kind) {
    const InterfaceTable& t = ifs.table(kind);
    for (std::size_t i = 0; i < t.size(); ++i) {
      const CellFace mcf = t.master_cf(i);
      a.code[std::size_t(cf_cell(mcf)) * kMaxFaces + cf_face(mcf)] = Adjacency::master(Index(i), kind);
      for (int s = 0; s < t.slaves_per_row; ++s)
        a.code[std::size_t(t.slave_cell(i, s)) * kMaxFaces + t.slave_face(i, s)] = Adjacency::slave(mcf);
    }
  }
  return a;
}

void update_adjacency(const Adjacency& old_adj, const Interfaces& old_ifs, std::span<const std::uint8_t> flag,
                      const SplitMap& map, const Mesh& now, SplitKind kind, Adjacency& adj, Interfaces& ifs) {
  const SplitFaces& sf = split_faces(kind);
  const ChildFaceTable& cfp = child_face_parent(kind);
  const FillLater<std::int32_t>& first = map.first;
  const Index nold = Index(flag.size());
  // The old cells, read from the new mesh: an unsplit cell is its own copy,
  // a split one's first child has its type and its children hold its
  // corners (SplitFaces::corner_at).
  auto old_type = [&](Index c) { return now.type[first[c]]; };
  auto old_corner = [&](Index c, int i) -> Index {
    if (!flag[c]) return now.nodes[now.offsets[first[c]] + i];
    const int at = sf.corner_at[static_cast<int>(old_type(c))][i];
    return now.nodes[now.offsets[first[c] + at / 8] + at % 8];
  };
  auto old_face_nodes = [&](Index c, int f, Index out[4]) {
    const FaceDef& fd = shape(old_type(c)).face[f];
    for (int k = 0; k < fd.n; ++k) out[k] = old_corner(c, fd.v[k]);
    return fd.n;
  };
  IMMERSE_VERIFY(now.num_cells() <= Adjacency::kMaxCells, "more cells than 32-bit adjacency codes hold");
  adj.code.resize(std::size_t(now.num_cells()) * kMaxFaces);  // every entry is written below

  // Does child face (k, f) of a split old cell of type t hold parent corner
  // x (x = -1: does it hold none)? corner(i) gives the cell's corner i
  // (old_corner, or a copy read once: each is three dependent loads).
  auto holds_by = [&](int t, int k, int f, Index x, auto&& corner) {
    const unsigned h = sf.held[t][k][f];
    if (x < 0) return h == 0;
    for (unsigned b = h; b; b &= b - 1)
      if (corner(std::countr_zero(b)) == x) return true;
    return false;
  };
  // The child face of split old cell q on its face g that holds corner x.
  auto child_holding_by = [&](Index q, int g, Index x, auto&& corner) {
    const int t = static_cast<int>(old_type(q));
    for (int i = 0; i < sf.on_count[t][g]; ++i) {
      const int kf = sf.on_face[t][g][i];
      if (holds_by(t, kf / 8, kf % 8, x, corner)) return pack_cf(first[q] + kf / 8, kf % 8);
    }
    throw InternalError("cell " + std::to_string(q) + " face " + std::to_string(g) +
                        ": no child face matches its neighbour's");
  };
  auto child_holding = [&](Index q, int g, Index x) {
    return child_holding_by(q, g, x, [&](int i) { return old_corner(q, i); });
  };
  // A corner of old face (q, g) that its sub-face, old face (c, f), shares;
  // -1 for none (the middle triangle).
  auto shared_corner = [&](Index c, int f, Index q, int g) -> Index {
    Index a[4], b[4];
    const int na = old_face_nodes(c, f, a), nb = old_face_nodes(q, g, b);
    for (int i = 0; i < na; ++i)
      for (int j = 0; j < nb; ++j)
        if (a[i] == b[j]) return a[i];
    return -1;
  };
  // A master corner that slave s of a row of `kind` holds (the paper's
  // slave node lists); -1 for none (the middle triangle).
  auto slave_corner = [](int kind, const auto* row_nodes, int s) -> Index {
    const KindDef& d = kind_def(kind);
    for (int i = 0; i < d.corners; ++i)
      if (const int j = d.slave_nodes[s * d.corners + i]; j <= d.corners) return row_nodes[j - 1];
    return -1;
  };
  // The hanging nodes of a new master face with corners fn, over split old
  // cell q's face g: q's new nodes on the face's edges and at its centre,
  // read from q's children (the nodes the midpoint maps would give, without
  // their lookups).
  // qc: q's corners (old_corner), which the caller reads once.
  auto hanging = [&](Index q, int g, const Index* fn, int nf, const Index* qc) {
    const int t = static_cast<int>(old_type(q));
    const int corners = shape(old_type(q)).corners;
    auto local = [&](Index x) {
      for (int i = 0; i < corners; ++i)
        if (qc[i] == x) return i;
      return -1;
    };
    auto made = [&](int j) -> Index {
      if (j < 0) return -1;
      const int at = sf.made_at[t][j];
      return now.nodes[now.offsets[first[q] + at / 8] + at % 8];
    };
    HangingNodes h;
    for (int k = 0; k < nf; ++k) {
      const int a = local(fn[k]), b = local(fn[(k + 1) % nf]);
      h.mid[k] = a < 0 || b < 0 ? -1 : made(sf.edge_made[t][a][b]);
    }
    h.centre = nf == 4 ? made(sf.face_made[t][g]) : -1;
    return h;
  };
  auto need_balance = [](bool ok) {
    IMMERSE_VERIFY(ok, "interfaces are kept through splits only with 2:1 balance");
  };

  // Fixed chunks of old cells, walked twice: first counting each chunk's
  // masters per kind, then, with rows numbered from a prefix sum of those
  // counts, writing every code and every row in place. Rows come out in new
  // cell order whatever the number of threads, and no master is held
  // between the walks.
  constexpr Index kChunk = 4096;
  const Index nchunks = (nold + kChunk - 1) / kChunk;
  std::vector<std::array<Index, 4>> rows(nchunks + 1, {0, 0, 0, 0});  // per chunk: its first row per kind
  // The kind of the master a split neighbour q makes of face g: fixed by the
  // face's shape and how many children cover it.
  auto new_kind = [&](Index q, int g) {
    const int t = static_cast<int>(old_type(q));
    return sf.on_count[t][g] == 2 ? kQuad2 : shape(old_type(q)).face[g].n == 3 ? kTri4 : kQuad4;
  };
  auto walk = [&](auto write, Index chunk) {
    constexpr bool kWrite = decltype(write)::value;
    Index row[4] = {0, 0, 0, 0};
    if constexpr (kWrite) std::copy_n(rows[chunk].begin(), 4, row);
    // The row's master (cell face) and its code.
    auto start_row = [&](CellFace mcf, int k) {
      InterfaceTable& tab = ifs.table(k);
      const Index w = row[k]++;
      tab.set_master(std::size_t(w), mcf);
      adj.code[std::size_t(cf_cell(mcf)) * kMaxFaces + cf_face(mcf)] = Adjacency::master(w, k);
      return std::pair<InterfaceTable&, Index>(tab, w);
    };
    auto set_slave = [](InterfaceTable& tab, Index w, int s, CellFace cf) { tab.set_slave(std::size_t(w), s, cf); };
    // A new master face mcf over the children of split old cell q on its
    // face g: its node list, and its slaves in the paper's order (slave s
    // is the child that holds the master corner the paper's slave s holds).
    auto new_master = [&](CellFace mcf, Index q, int g) {
      const int kd = new_kind(q, g);
      if constexpr (!kWrite) {
        ++row[kd];
      } else {
        Index fn[4], nodes[9];
        const int nf = face_nodes(now, cf_cell(mcf), cf_face(mcf), fn);
        Index qc[8];
        for (int i = 0; i < shape(old_type(q)).corners; ++i) qc[i] = old_corner(q, i);
        const int k = master_layout(fn, nf, hanging(q, g, fn, nf, qc), nodes);
        IMMERSE_VERIFY(k == kd, "a master face whose hanging nodes are missing");
        auto [tab, w] = start_row(mcf, k);
        std::copy_n(nodes, tab.nodes_per_row, tab.nodes.begin() + tab.nodes_per_row * w);
        for (int s = 0; s < tab.slaves_per_row; ++s)
          set_slave(tab, w, s, child_holding_by(q, g, slave_corner(k, nodes, s), [&](int i) { return qc[i]; }));
      }
    };
    for (Index c = chunk * kChunk; c < std::min(nold, (chunk + 1) * kChunk); ++c) {
      const int t = static_cast<int>(old_type(c));
      if (!flag[c]) {
        const Index n = first[c];
        AdjCode* out = adj.code.data() + std::size_t(n) * kMaxFaces;
        if constexpr (kWrite) std::fill(out, out + kMaxFaces, Adjacency::kBoundary);
        for (int f = 0; f < shape(old_type(c)).faces; ++f) {
          const Index e = old_adj.at(c, f);
          if (e == Adjacency::kBoundary) continue;
          if (e >= 0) {
            const Index q = cf_cell(e);
            const int g = cf_face(e);
            if (flag[q]) {  // the neighbour split: this face becomes a master
              new_master(pack_cf(n, f), q, g);
            } else if constexpr (kWrite) {
              out[f] = pack_cf(first[q], g);
            }
          } else if (Adjacency::is_slave(e)) {
            if constexpr (kWrite) {
              const Index m = cf_cell(Adjacency::master_of(e));
              const int g = cf_face(Adjacency::master_of(e));
              out[f] = !flag[m] ? Adjacency::slave(pack_cf(first[m], g))
                                : child_holding(m, g, shared_corner(c, f, m, g));  // now conforming
            }
          } else {  // a master whose slaves stay as they are
            const int k = Adjacency::kind_of(e);
            if constexpr (!kWrite) {
              ++row[k];
            } else {
              const InterfaceTable& otab = old_ifs.table(k);
              const Index orow = Adjacency::row_of(e);
              auto [tab, w] = start_row(pack_cf(n, f), k);
              std::copy_n(otab.nodes.begin() + otab.nodes_per_row * orow, otab.nodes_per_row,
                          tab.nodes.begin() + tab.nodes_per_row * w);
              for (int s = 0; s < tab.slaves_per_row; ++s) {
                const Index sc = otab.slave_cell(std::size_t(orow), s);
                need_balance(!flag[sc]);
                set_slave(tab, w, s, pack_cf(first[sc], otab.slave_face(std::size_t(orow), s)));
              }
            }
          }
        }
        continue;
      }
      const SplitDef& d = split_tables(kind)[t];
      // Corners read once for all the children: this cell's (when writing),
      // and each split neighbour's on the face it shares (qc[F]: the
      // corners of face g of the neighbour across parent face F, by the
      // neighbour's corner number; the others unread).
      [[maybe_unused]] Index cc[8], qc[kMaxFaces][8];
      [[maybe_unused]] unsigned have = 0;
      if constexpr (kWrite)
        for (int i = 0; i < shape(old_type(c)).corners; ++i) cc[i] = old_corner(c, i);
      auto corner_c = [&](int i) {
        if constexpr (kWrite) return cc[i];
        else return old_corner(c, i);
      };
      // The child face of split neighbour q on its face g (across parent
      // face F) that holds the parent corner child face (k, f) holds.
      [[maybe_unused]] auto across = [&](int F, Index q, int g, int k, int f) {
        if (!((have >> F) & 1)) {
          const FaceDef& fd = shape(old_type(q)).face[g];
          for (int i = 0; i < fd.n; ++i) qc[F][fd.v[i]] = old_corner(q, fd.v[i]);
          have |= 1u << F;
        }
        const unsigned h = sf.held[t][k][f];
        return child_holding_by(q, g, h ? cc[std::countr_zero(h)] : -1, [&](int i) { return qc[F][i]; });
      };
      for (int k = 0; k < d.children; ++k) {
        const Index n = first[c] + k;
        AdjCode* out = adj.code.data() + std::size_t(n) * kMaxFaces;
        if constexpr (kWrite) std::fill(out, out + kMaxFaces, Adjacency::kBoundary);
        for (int f = 0; f < shape(d.child[k].type).faces; ++f) {
          const int F = cfp[t][k][f];
          if (F < 0) {
            if constexpr (kWrite) {
              const int sib = sf.sibling[t][k][f];
              out[f] = pack_cf(first[c] + sib / 8, sib % 8);
            }
            continue;
          }
          const Index e = old_adj.at(c, F);
          if (e == Adjacency::kBoundary) continue;
          if (e >= 0) {
            if constexpr (kWrite) {
              const Index q = cf_cell(e);
              const int g = cf_face(e);
              out[f] = flag[q] ? across(F, q, g, k, f) : Adjacency::slave(pack_cf(first[q], g));
            }
          } else if (Adjacency::is_slave(e)) {
            // The parent was a slave: its master split too (balance), and
            // the master's child on this face is the new master.
            if constexpr (kWrite) {
              const Index m = cf_cell(Adjacency::master_of(e));
              const int g = cf_face(Adjacency::master_of(e));
              need_balance(flag[m] != 0);
              out[f] = Adjacency::slave(child_holding(m, g, shared_corner(c, F, m, g)));
            }
          } else {
            // The parent was a master: this child face is one of the old
            // slave faces, now conforming or itself a master.
            const InterfaceTable& tab = old_ifs.table(Adjacency::kind_of(e));
            const std::size_t orow = std::size_t(Adjacency::row_of(e));
            const RowId* rn = tab.nodes.data() + std::size_t(tab.nodes_per_row) * orow;
            int s = 0;
            while (s < tab.slaves_per_row && !holds_by(t, k, f, slave_corner(Adjacency::kind_of(e), rn, s), corner_c))
              ++s;
            IMMERSE_VERIFY(s < tab.slaves_per_row, "a master's child face is none of its slave faces");
            const Index sc = tab.slave_cell(orow, s);
            const int g = tab.slave_face(orow, s);
            if (flag[sc]) {
              new_master(pack_cf(n, f), sc, g);
            } else if constexpr (kWrite) {
              out[f] = pack_cf(first[sc], g);
            }
          }
        }
      }
    }
    if constexpr (!kWrite) std::copy_n(row, 4, rows[chunk + 1].begin());
  };

  tbb::parallel_for(Index(0), nchunks, [&](Index chunk) { walk(std::false_type{}, chunk); });
  for (Index k = 0; k < nchunks; ++k)  // rows[k]: the rows of the chunks before k
    for (int kd = 1; kd < 4; ++kd) rows[k + 1][kd] += rows[k][kd];
  ifs = Interfaces{};
  for (int kd = 1; kd < 4; ++kd) {
    ifs.table(kd).resize(std::size_t(rows[nchunks][kd]));
  }
  tbb::parallel_for(Index(0), nchunks, [&](Index chunk) { walk(std::true_type{}, chunk); });
}

}  // namespace immerse
