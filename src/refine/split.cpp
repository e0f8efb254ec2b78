#include "refine/split.hpp"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>

#include "core/error.hpp"
#include "core/parallel_arrays.hpp"
#include "refine/split_faces.hpp"
#include "refine/split_tables.hpp"

namespace immerse {

namespace {

// Corners of all children of a parent of each type.
int child_corners(const SplitDef& d) {
  int n = 0;
  for (int c = 0; c < d.children; ++c) n += shape(d.child[c].type).corners;
  return n;
}

int num_from(const NewNodeDef& nd) {
  return nd.kind == NewNodeKind::Edge ? 2 : nd.kind == NewNodeKind::Face ? 4 : 8;
}

// The map of new node nd (null for a cell centre, which belongs to its cell
// alone).
KeyMap* map_of(const NewNodeDef& nd, Midpoints& mids) {
  return nd.kind == NewNodeKind::Edge ? &mids.edge : nd.kind == NewNodeKind::Face ? &mids.quad : nullptr;
}

// The map and key of new node nd of a cell with corners cn (null map: a
// cell centre).
KeyMap* key_for(const NewNodeDef& nd, const NodeId* cn, Midpoints& mids, std::uint64_t& key) {
  if (nd.kind == NewNodeKind::Edge) {
    key = edge_key(cn[nd.from[0] - 1], cn[nd.from[1] - 1]);
  } else if (nd.kind == NewNodeKind::Face) {
    const Index q[4] = {cn[nd.from[0] - 1], cn[nd.from[1] - 1], cn[nd.from[2] - 1], cn[nd.from[3] - 1]};
    key = quad_key(q);
  }
  return map_of(nd, mids);
}

// Most new nodes of a cell: a hexahedron's 12 edges, 6 faces and centre.
constexpr int kMaxNew = 19;

// The maps, keys and homes of all new nodes of a cell (null map: its
// centre), with their slots prefetched: the lookups that follow then
// overlap, and hash no key again. After the maps' reserve().
struct CellKeys {
  KeyMap* map[kMaxNew];
  std::uint64_t key[kMaxNew];
  std::size_t home[kMaxNew];
  void load(const SplitDef& d, const NodeId* cn, Midpoints& mids) {
    for (int k = 0; k < d.new_nodes; ++k) {
      map[k] = key_for(d.made[k], cn, mids, key[k]);
      if (map[k]) {
        home[k] = map[k]->home_of(key[k]);
        map[k]->prefetch_at(home[k]);
      }
    }
  }
};

// The bits set in v. std::popcount calls libgcc on the baseline x86-64
// target (no POPCNT), 4 % of the split's time where the children are written.
inline int count_bits(std::uint32_t v) {
  v = v - ((v >> 1) & 0x55555555u);
  v = (v & 0x33333333u) + ((v >> 2) & 0x33333333u);
  return int((((v + (v >> 4)) & 0x0f0f0f0fu) * 0x01010101u) >> 24);
}

// Fixed chunks of cells: node numbering follows cell order whatever the
// number of threads.
constexpr Index kChunk = 2048;

// How many flagged cells ahead the map passes start their loads.
constexpr int kAhead = 4;

}  // namespace

Mesh split_cells(Mesh m, std::span<const std::uint8_t> flag, Midpoints& mids, SplitMap* map, SplitKind kind) {
  return split_cells_from(m, flag, mids, map, kind);
}

// Three parallel phases over fixed chunks of cells:
//   1. every flagged cell claims the edge and face nodes it needs in the
//      midpoint maps (the smallest claimant cell owns a new one);
//   2. each chunk counts the nodes its cells own (and cell centres), a prefix
//      sum over chunks gives their ids, and the owners place them;
//   3. the children are written at offsets known from a prefix sum; a node
//      another cell owns is numbered from that cell's first owned id, which
//      phase 2 keeps (the maps may go before the new cells are made).
Mesh split_cells_from(Mesh& m, std::span<const std::uint8_t> flag, Midpoints& mids, SplitMap* map, SplitKind kind,
                      SplitMaps maps) {
  const auto& splits = split_tables(kind);
  const Index nc = m.num_cells();
  const Index nchunks = (nc + kChunk - 1) / kChunk;
  // Per chunk: new cells, new corners, edge and face claims; then prefix
  // sums over chunks and, within each chunk, over its cells.
  struct Counts {
    Index cells = 0, corners = 0, flagged = 0;
    std::size_t edges = 0, faces = 0;
  };
  std::vector<Counts> per(nchunks + 1);
  // And per thread, the claims of each bucket of places, the edges' then the
  // faces' (for the maps' layout, below).
  const std::size_t buckets = KeyMap::buckets_for(m.num_nodes());
  tbb::enumerable_thread_specific<std::vector<std::uint32_t>> per_thread(
      [&] { return std::vector<std::uint32_t>(2 * buckets, 0); });
  tbb::parallel_for(Index(0), nchunks, [&](Index chunk) {
    Counts n;
    std::vector<std::uint32_t>& h = per_thread.local();
    for (Index c = chunk * kChunk; c < std::min(nc, (chunk + 1) * kChunk); ++c) {
      const int t = static_cast<int>(m.type[c]);
      if (!flag[c]) {
        n.cells += 1;
        n.corners += m.offsets[c + 1] - m.offsets[c];
        continue;
      }
      IMMERSE_VERIFY(splits[t].children > 0, "a cell of a type this split kind cannot refine was flagged");
      IMMERSE_VERIFY(m.level[c] < 127, "refinement level overflow");
      IMMERSE_VERIFY(splits[t].new_nodes <= kMaxNew, "a split table with too many new nodes");
      n.flagged += 1;
      n.cells += splits[t].children;
      n.corners += child_corners(splits[t]);
      const NodeId* cn = m.nodes.data() + m.offsets[c];
      for (int k = 0; k < splits[t].new_nodes; ++k) {
        std::uint64_t key;
        if (KeyMap* km = key_for(splits[t].made[k], cn, mids, key)) {
          const bool face = km == &mids.quad;
          n.edges += !face;
          n.faces += face;
          ++h[face * buckets + KeyMap::bucket(key)];
        }
      }
    }
    per[chunk + 1] = n;
  });
  for (Index k = 0; k < nchunks; ++k) {  // per[k]: the counts before chunk k
    per[k + 1].cells += per[k].cells;
    per[k + 1].corners += per[k].corners;
    per[k + 1].flagged += per[k].flagged;
    per[k + 1].edges += per[k].edges;
    per[k + 1].faces += per[k].faces;
  }
  FillLater<std::int32_t> first(nc + 1);
  tbb::parallel_for(Index(0), nchunks, [&](Index chunk) {
    Index cells = per[chunk].cells;
    for (Index c = chunk * kChunk; c < std::min(nc, (chunk + 1) * kChunk); ++c) {
      first[c] = std::int32_t(cells);
      cells += flag[c] ? splits[static_cast<int>(m.type[c])].children : 1;
    }
  });
  first[nc] = std::int32_t(per[nchunks].cells);
  // The pipeline refuses a pass that could overflow (check_partition_cells).
  IMMERSE_VERIFY(per[nchunks].corners <= kMaxConnectivity, "more corners than 32-bit offsets hold");

  // 1. Claims. The tag orders claimants by cell, then by local node. First
  // each map is laid out by place (key_map.hpp) for this pass's claims, so
  // that a cell's keys lie near those of the cells before it: on the
  // micro-benchmark's 262,144 hexahedra the split went from 280 to 210 ms on
  // one core. Most claims are shared, an edge inside a refined region by
  // about four cells, a face by two (the suite's level-6 pass: 2.6 claims
  // per new edge key, 1.8 per face), so the regions get fewer slots than
  // claims: 1.5 slots for each key expected at these rates.
  constexpr double kEdgeKeysPerClaim = 0.4, kFaceKeysPerClaim = 5.0 / 9.0;
  {
    std::vector<std::uint32_t> claims(2 * buckets, 0);
    for (const auto& h : per_thread)
      tbb::parallel_for(tbb::blocked_range<std::size_t>(0, claims.size(), 1 << 14), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t b = r.begin(); b < r.end(); ++b) claims[b] += h[b];
      });
    mids.edge.lay_out(std::span(claims).first(buckets), 1.5 * kEdgeKeysPerClaim, 1.3);
    mids.quad.lay_out(std::span(claims).last(buckets), 1.5 * kFaceKeysPerClaim, 1.3);
  }
  // Then in rounds of chunks, each reserving room for every key it could add
  // (nothing moves while threads insert) and for the keys it is expected to
  // add, at the rate of new keys a claim in the rounds before: where cells
  // share fewer keys than above (a thin refined shell) the layout is too
  // small, and a table more than two thirds full probes long.
  constexpr Index kRounds = 8;
  const std::size_t edges_before = mids.edge.size(), faces_before = mids.quad.size();
  // The slot of each new node of each flagged cell (by its rank among the
  // flagged cells), so that the phases below skip hashing and probing.
  // A slot's place is also its claim's tag (phase 1; phase 2 reads it as
  // the owner's place), so it must fit 32 bits: the corners' bound above
  // keeps it there (24 corners or more a split).
  IMMERSE_VERIFY(per[nchunks].flagged * kMaxNew <= Index(UINT32_MAX), "more new nodes than 32-bit tags hold");
  FillLater<std::uint32_t> slot(std::size_t(per[nchunks].flagged) * kMaxNew);
  std::vector<std::array<std::size_t, 2>> taken(kRounds);  // the maps' epochs each round's slots are of
  std::vector<std::size_t> added(2 * nchunks, 0);  // new edge and face keys per chunk
  auto chunks_of = [&](Index r) { return std::pair<Index, Index>(nchunks * r / kRounds, nchunks * (r + 1) / kRounds); };
  // Walks the flagged cells of a chunk, fn(c, rank, split definition), with
  // ahead(c, rank, d) called kAhead flagged cells before: a pass that starts
  // a cell's loads there finds them in cache (a cell's own loads, issued
  // together, still waited on each other).
  auto flagged_cells_ahead = [&](Index chunk, auto&& ahead, auto&& fn) {
    const Index end = std::min(nc, (chunk + 1) * kChunk), rank0 = per[chunk].flagged;
    Index ring[kAhead];
    Index next = chunk * kChunk, in = 0;  // the next cell to look at, the cells handed to `ahead`
    auto feed = [&] {
      while (next < end && !flag[next]) ++next;
      if (next == end) return;
      ring[in % kAhead] = next;
      ahead(next, rank0 + in, splits[static_cast<int>(m.type[next])]);
      ++next;
      ++in;
    };
    for (int i = 0; i < kAhead; ++i) feed();
    for (Index out = 0; out < in; ++out) {
      const Index c = ring[out % kAhead];
      fn(c, rank0 + out, splits[static_cast<int>(m.type[c])]);
      feed();
    }
  };
  auto flagged_cells = [&](Index chunk, auto&& fn) {
    flagged_cells_ahead(chunk, [](Index, Index, const SplitDef&) {}, fn);
  };
  for (Index r = 0; r < kRounds; ++r) {
    const auto [c0, c1] = chunks_of(r);
    if (c0 == c1) continue;
    const std::size_t ce = per[c1].edges - per[c0].edges, cq = per[c1].faces - per[c0].faces;
    const std::size_t se = per[c0].edges - per[0].edges, sq = per[c0].faces - per[0].faces;
    const double re = se ? double(mids.edge.size() - edges_before) / double(se) : kEdgeKeysPerClaim;
    const double rq = sq ? double(mids.quad.size() - faces_before) / double(sq) : kFaceKeysPerClaim;
    mids.edge.reserve(mids.edge.size() + std::size_t(re * double(ce)), mids.edge.size() + ce);
    mids.quad.reserve(mids.quad.size() + std::size_t(rq * double(cq)), mids.quad.size() + cq);
    IMMERSE_VERIFY(mids.edge.capacity() <= (std::size_t(1) << 32) && mids.quad.capacity() <= (std::size_t(1) << 32),
                   "a midpoint map too large for 32-bit slots");
    taken[r] = {mids.edge.epoch(), mids.quad.epoch()};
    tbb::parallel_for(c0, c1, [&](Index chunk) {
      std::size_t edges = 0, faces = 0;
      CellKeys keys[kAhead];
      flagged_cells_ahead(
          chunk,
          [&](Index c, Index rank, const SplitDef& d) {
            keys[rank % kAhead].load(d, m.nodes.data() + m.offsets[c], mids);
          },
          [&](Index, Index rank, const SplitDef& d) {
            const CellKeys& ck = keys[rank % kAhead];
            for (int k = 0; k < d.new_nodes; ++k)
              if (ck.map[k])
                slot[rank * kMaxNew + k] =
                    std::uint32_t(ck.map[k]->claim_from(ck.home[k], ck.key[k], rank * kMaxNew + k,
                                                        ck.map[k] == &mids.quad ? faces : edges));
          });
      added[2 * chunk] = edges;
      added[2 * chunk + 1] = faces;
    });
    for (Index k = c0; k < c1; ++k) {
      mids.edge.claimed(added[2 * k]);
      mids.quad.claimed(added[2 * k + 1]);
    }
  }
  // A later round that rehashed moved the keys of the rounds before it.
  for (Index r = 0; r < kRounds; ++r) {
    const auto [c0, c1] = chunks_of(r);
    if (c0 == c1 || (taken[r][0] == mids.edge.epoch() && taken[r][1] == mids.quad.epoch())) continue;
    tbb::parallel_for(c0, c1, [&](Index chunk) {
      flagged_cells(chunk, [&](Index c, Index rank, const SplitDef& d) {
        CellKeys ck;
        ck.load(d, m.nodes.data() + m.offsets[c], mids);
        for (int k = 0; k < d.new_nodes; ++k)
          if (ck.map[k]) slot[rank * kMaxNew + k] = std::uint32_t(ck.map[k]->slot_of(ck.key[k]));
      });
    });
  }
  // Starts loading the slots of cell `rank`'s new nodes, so that the
  // accesses that follow overlap.
  auto prefetch_slots = [&](Index, Index rank, const SplitDef& d) {
    for (int k = 0; k < d.new_nodes; ++k)
      if (KeyMap* km = map_of(d.made[k], mids)) km->prefetch_at(slot[rank * kMaxNew + k]);
  };

  // 2. Ids and coordinates of the nodes each chunk owns.
  // A claim's tag is its place in `slot` (rank * kMaxNew + k): ordered as
  // the cells, and it tells a cell where its owner's nodes are numbered.
  // Per flagged cell (by rank), a bit per new node: bits 0-18 the nodes it
  // owns, bits 32-50 those an earlier pass made (their ids known).
  FillLater<std::uint64_t> owned(std::size_t(per[nchunks].flagged));
  std::vector<Index> node_base(nchunks + 1, 0);
  // Each slot then holds the id of a node an earlier pass made, or the tag
  // of the claim that owns the node: one read of the maps, here, instead of
  // a second after the owners number their nodes.
  tbb::parallel_for(Index(0), nchunks, [&](Index chunk) {
    Index n = 0;
    flagged_cells_ahead(chunk, prefetch_slots, [&](Index, Index rank, const SplitDef& d) {
      std::uint64_t bits = 0;
      for (int k = 0; k < d.new_nodes; ++k) {
        const KeyMap* km = map_of(d.made[k], mids);
        if (!km) {
          bits |= std::uint64_t(1) << k;
          continue;
        }
        std::uint32_t& s = slot[rank * kMaxNew + k];
        const std::int64_t owner = km->owner_at(s);
        if (owner == rank * kMaxNew + k) {
          bits |= std::uint64_t(1) << k;
        } else if (owner < 0) {
          bits |= std::uint64_t(1) << (32 + k);
          s = std::uint32_t(km->value_at(s));
        } else {
          s = std::uint32_t(owner);
        }
      }
      owned[rank] = bits;
      n += count_bits(std::uint32_t(bits));
    });
    node_base[chunk + 1] = n;
  });
  node_base[0] = m.num_nodes();
  for (Index k = 0; k < nchunks; ++k) node_base[k + 1] += node_base[k];
  // The pipeline refuses a pass that could overflow (node bound, memory guard).
  IMMERSE_VERIFY(node_base[nchunks] <= kMaxNodes, "more nodes than 32-bit node ids hold");
  // The id of each flagged cell's first owned node.
  FillLater<std::uint32_t> first_owned(std::size_t(per[nchunks].flagged));
  FillLater<double>& xyz = m.xyz;  // the old coordinates, then the new; moved to the result
  parallel_grow(xyz, 3 * std::size_t(node_base[nchunks]));
  const bool keep_maps = maps == SplitMaps::Kept;
  tbb::parallel_for(Index(0), nchunks, [&](Index chunk) {
    Index id = node_base[chunk];
    flagged_cells(chunk, [&](Index c, Index rank, const SplitDef& d) {
      first_owned[rank] = std::uint32_t(id);
      const std::uint32_t mine = std::uint32_t(owned[rank]);
      if (!mine) return;
      const NodeId* cn = m.nodes.data() + m.offsets[c];
      for (int k = 0; k < d.new_nodes; ++k) {
        if (!((mine >> k) & 1)) continue;
        // The paper's formulas: the mean of the defining corners.
        const NewNodeDef& nd = d.made[k];
        const int nf = num_from(nd);
        double p[3] = {0, 0, 0};
        for (int i = 0; i < nf; ++i)
          for (int dd = 0; dd < 3; ++dd) p[dd] += xyz[3 * cn[nd.from[i] - 1] + dd];
        for (int dd = 0; dd < 3; ++dd) xyz[3 * id + dd] = p[dd] / nf;
        if (keep_maps)
          if (KeyMap* km = map_of(nd, mids)) km->set_at(slot[rank * kMaxNew + k], id);
        ++id;
      }
    });
  });
  if (!keep_maps) mids = Midpoints{};
  // The id of new node k of the cell of rank r, from what the passes above
  // kept: an earlier pass's, or counted among its owner's (itself or the
  // claim its slot names).
  auto node_id = [&](Index r, int k) -> Index {
    const std::uint64_t bits = owned[r];
    if ((bits >> (32 + k)) & 1) return slot[r * kMaxNew + k];
    const std::uint32_t tag = (bits >> k) & 1 ? std::uint32_t(r * kMaxNew + k) : slot[r * kMaxNew + k];
    const std::uint32_t owner = tag / kMaxNew, at = tag % kMaxNew;
    return Index(first_owned[owner]) + count_bits(std::uint32_t(owned[owner]) & ((1u << at) - 1));
  };

  // 3. The new cells.
  Mesh out;
  out.patches = std::move(m.patches);
  out.input_tag = std::move(m.input_tag);
  const Index nout = first[nc];
  out.type.resize(nout);
  out.level.resize(nout);
  out.root.resize(nout);
  out.offsets.resize(nout + 1);
  out.nodes.resize(per[nchunks].corners);
  out.offsets[0] = 0;
  tbb::parallel_for(Index(0), nchunks, [&](Index chunk) {
    Index rank = per[chunk].flagged;
    Index at = per[chunk].corners;  // the next corner this chunk writes
    Index loc[27];
    for (Index c = chunk * kChunk; c < std::min(nc, (chunk + 1) * kChunk); ++c) {
      Index o = first[c];
      const NodeId* cn = m.nodes.data() + m.offsets[c];
      if (!flag[c]) {
        const Index len = m.offsets[c + 1] - m.offsets[c];
        std::copy(cn, cn + len, out.nodes.begin() + at);
        out.type[o] = m.type[c];
        out.level[o] = m.level[c];
        out.root[o] = m.root[c];
        at += len;
        out.offsets[o + 1] = Offset(at);
        continue;
      }
      const SplitDef& d = splits[static_cast<int>(m.type[c])];
      const int corners = shape(m.type[c]).corners;
      std::copy(cn, cn + corners, loc);
      for (int k = 0; k < d.new_nodes; ++k) loc[corners + k] = node_id(rank, k);
      ++rank;
      for (int k = 0; k < d.children; ++k, ++o) {
        const ChildDef& ch = d.child[k];
        const int nn = shape(ch.type).corners;
        for (int i = 0; i < nn; ++i) out.nodes[at++] = loc[ch.n[i] - 1];
        out.type[o] = ch.type;
        out.level[o] = std::int8_t(m.level[c] + 1);
        out.root[o] = m.root[c];
        out.offsets[o + 1] = Offset(at);
      }
    }
  });
  out.xyz = std::move(xyz);
  // Boundary faces: an unsplit owner keeps its face; a split owner hands it to
  // the children faces that lie on it (child-face -> parent-face table).
  const Boundary& b = m.boundary;
  Boundary& nb = out.boundary;
  const ChildFaceTable& cfp = child_face_parent(kind);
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
