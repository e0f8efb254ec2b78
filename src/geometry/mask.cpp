#include "geometry/mask.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <climits>
#include <cmath>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "core/error.hpp"
#include "mesh/face_match.hpp"
#include "mesh/measures.hpp"

namespace immerse {
namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// Union-find over cell indices, joined from all threads. A root is linked
// only under a smaller root (by compare-and-swap, or by a plain store from
// the one thread that owns both sets: join_alone), so a region's root is its
// smallest cell whatever the order of the joins (a deterministic seed).
// Path halving is safe beside the links: a cell that is no root only ever
// moves up its own chain. After the joins, flatten() points every cell at
// its root and root() reads it.
class Regions {
 public:
  // 32 bits a cell: 15 MB less at the level-6 case's mask, whose regions
  // sit beside the mesh, its adjacency and the body's tree. A partition's
  // cells are far fewer than 2^31 (the refinement's adjacency holds at most
  // 2^27).
  using Id = std::int32_t;
  explicit Regions(Index n) : parent_(checked(n)) {
    tbb::parallel_for(Id(0), Id(n), [&](Id c) { parent_[c].store(c, std::memory_order_relaxed); });
  }
  void join(Index ia, Index ib) {
    Id a = Id(ia), b = Id(ib);
    for (;;) {
      a = find(a);
      b = find(b);
      if (a == b) return;
      if (a < b) std::swap(a, b);
      Id expect = a;  // a is still a root, or another thread linked it: find again
      if (parent_[a].compare_exchange_strong(expect, b, std::memory_order_acq_rel)) return;
    }
  }
  // The same join from the one thread that owns both cells' sets until the
  // next parallel pass (a chunk's cells joined only to each other): plain
  // stores, no compare-and-swap, which would hold up every load behind it.
  void join_alone(Index ia, Index ib) {
    const Id a = find(Id(ia)), b = find(Id(ib));
    if (a == b) return;
    parent_[std::max(a, b)].store(std::min(a, b), std::memory_order_relaxed);
  }
  void flatten() {
    tbb::parallel_for(Id(0), Id(parent_.size()), [&](Id c) { parent_[c].store(find(c), std::memory_order_relaxed); });
  }
  Index root(Index c) const { return parent_[c].load(std::memory_order_relaxed); }
  void release() { Pooled<std::atomic<Id>>().swap(parent_); }

 private:
  Id find(Id a) {
    for (;;) {
      const Id p = parent_[a].load(std::memory_order_acquire);
      if (p == a) return a;
      const Id g = parent_[p].load(std::memory_order_acquire);
      if (g != p) parent_[a].store(g, std::memory_order_release);
      a = g;
    }
  }
  static std::size_t checked(Index n) {
    if (n > Index(INT32_MAX))
      throw InputError("", "the mask labels at most 2^31 - 1 cells in one partition (" + std::to_string(n) + " given)");
    return std::size_t(n);
  }
  Pooled<std::atomic<Id>> parent_;
};

// The indices i < n where keep(i), in increasing order, found by all threads
// (chunk by chunk, then joined in chunk order).
template <class Keep>
Pooled<Index> indices_where(Index n, Keep&& keep) {
  constexpr Index kChunk = Index(1) << 15;
  const Index nchunks = (n + kChunk - 1) / kChunk;
  std::vector<std::vector<Index>> part(nchunks);
  tbb::parallel_for(Index(0), nchunks, [&](Index k) {
    for (Index i = k * kChunk; i < std::min(n, (k + 1) * kChunk); ++i)
      if (keep(i)) part[k].push_back(i);
  });
  std::size_t total = 0;
  for (const auto& p : part) total += p.size();
  Pooled<Index> out;
  out.reserve(total);
  for (const auto& p : part) out.insert(out.end(), p.begin(), p.end());
  return out;
}

// Stores from several threads into one entry; each writes the same value
// (or the order does not matter), and atomic_ref makes that defined.
template <class T>
void store(T& x, T v) {
  std::atomic_ref<T>(x).store(v, std::memory_order_relaxed);
}

// Where the detours of label_by_crossings pass: fractions of a cell's box
// along each axis, irrational-looking so that no mesh or body built on round
// numbers lines up with them.
constexpr double kDetours[3][3] = {
    {0.3183099, 0.5772157, 0.4142136}, {0.6931472, 0.2360680, 0.7320508}, {0.4472136, 0.8660254, 0.1415927}};

// Labels of a cut cell's points from a point of it whose winding number is
// known: w(x) = w(k) + the signed crossings of the segment k-x, which stays
// inside the cell and so meets only triangles whose boxes meet the cell's.
// On a closed surface w is an integer off it, known at every node of an
// uncut cell (its region's); from there the labels spread through the cut
// cells in rounds. A segment that meets an edge or corner of the surface is
// not counted: the point is tried along detours, then left to the next
// round, or to a winding query. A point on the surface is labelled inside.
// Sets the labels of the cut cells and of every node (those in `alone`,
// which only cut cells touch, by crossings; the others their uncut cells'
// region's); returns the number of points labelled by crossings. `alone`
// comes in with the nodes of the cut cells (`cut_cells`, in order) set, and
// leaves with those of the uncut cells cleared (where the pass over the
// uncut cells gave them a winding number).
template <class Prepare, class Query>
Index label_by_crossings(const Mesh& m, const Pooled<std::uint8_t>& cut, std::span<const Index> cut_cells,
                         Pooled<std::uint8_t>& alone, Regions& reg, std::span<const Index> seeds, std::span<const std::int32_t> seed_w,
                         const BodyIndex& index, std::size_t block, Mask& out, Prepare&& prepare,
                         Query&& first_inside) {
  const Index nc = m.num_cells(), nn = m.num_nodes();
  // A node of an uncut cell lies off the closed surface, so every uncut cell
  // around it gives it the same (its region's) winding number: its root's,
  // found among the seeds (the roots, in increasing order). One store a
  // corner (the flags follow from it in a pass over the nodes: three stores
  // a corner took 10-13 ms on the 1-million-triangle case).
  constexpr std::int32_t kNone = INT32_MIN;  // no uncut cell touches the node
  Pooled<std::int32_t> node_w(nn, kNone);
  tbb::parallel_for(Index(0), nc, [&](Index c) {
    if (cut[c]) return;
    const std::int32_t w = seed_w[std::lower_bound(seeds.begin(), seeds.end(), reg.root(c)) - seeds.begin()];
    for (const Index n : m.cell_nodes(c)) store(node_w[n], w);
  });
  Pooled<std::uint8_t> known(nn);
  tbb::parallel_for(Index(0), nn, [&](Index n) {
    const bool region = node_w[n] != kNone;
    known[n] = region;
    alone[n] = alone[n] && !region;
    if (!region) node_w[n] = 0;
  });
  Pooled<Index> todo(cut_cells.begin(), cut_cells.end());  // the cells of a round
  // Per cell of a round: the winding numbers of its centre and corners.
  struct Found {
    std::int32_t w[9];
    std::uint8_t ok[9];  // 1: counted; 2: on the surface; 0: not (no known corner yet, or a degenerate crossing)
  };
  Index labelled = 0;
  // The first corner of cell c to count from (its winding number known, off
  // the surface), -1 if none yet.
  auto origin = [&](Index c) {
    auto cn = m.cell_nodes(c);
    for (std::size_t k = 0; k < cn.size(); ++k)
      if (known[cn[k]] == 1) return int(k);
    return -1;
  };
  // Owners: a node that several cut cells share is counted once a round, by
  // the first cell of the round (its place in the list) that has a corner to
  // count from. (Every cell counted every corner before: about 1.8 counts a
  // node.) The label does not depend on which cell counts it; a node its
  // owner could not count (every detour met an edge, off the surface) is
  // left to a winding query. Without owners (a list too long for their
  // 32 bits), every cell counts every corner.
  const bool owned = todo.size() < std::size_t(INT32_MAX);
  Pooled<std::int32_t> owner(owned ? nn : 0);
  // Counts the crossings of a block of a round's cells (the cut cells whose
  // centre is still unknown), todo[b, e), into `found`.
  Pooled<Found> found;
  auto count_crossings = [&](std::size_t b, std::size_t e) {
    found.resize(e - b);
    tbb::parallel_for(b, e, [&](std::size_t i) {
      const Index c = todo[i];
      Found& f = found[i - b];
      std::fill(std::begin(f.ok), std::end(f.ok), 0);
      const int from = origin(c);
      if (from < 0) return;
      auto cn = m.cell_nodes(c);
      const double* a = m.point(cn[from]);
      // The centre and the corners not known yet, from corner `from`.
      const Vec3 g = cell_centroid(m, c);
      const double* x[9];
      int slot[9], count = 0;
      x[count] = g.data(), slot[count++] = 0;
      for (std::size_t k = 0; k < cn.size(); ++k)
        if (!known[cn[k]] && (!owned || owner[cn[k]] == std::int32_t(i)))
          x[count] = m.point(cn[k]), slot[count++] = 1 + int(k);
      // The triangles the segments can meet: those near their box (mostly
      // the centre's and one corner's: an eighth of the cell's box).
      double lo[3] = {a[0], a[1], a[2]}, hi[3] = {a[0], a[1], a[2]};
      for (int k = 0; k < count; ++k)
        for (int d = 0; d < 3; ++d) {
          lo[d] = std::min(lo[d], x[k][d]);
          hi[d] = std::max(hi[d], x[k][d]);
        }
      thread_local std::vector<std::int32_t> among;
      among.clear();
      index.near_box(lo, hi, among);
      int change[9];
      bool ok[9];
      index.winding_changes(a, x, count, among, change, ok);
      // A segment that met an edge or corner is counted again along two
      // legs, through a point of the cell's box placed nowhere special: a
      // mesh lined up with a faceted body (a cylinder's seams on the mesh's
      // planes) meets edges on many straight segments, and each such point
      // would otherwise cost a winding query, and the first one the
      // winding tree's build. Both legs stay in the box, and `among` is
      // made again for it. A point on the surface fails every leg.
      int left[9], nl = 0;
      for (int k = 0; k < count; ++k)
        if (!ok[k]) left[nl++] = k;
      if (nl > 0) {
        cell_bbox(m, c, lo, hi);
        among.clear();
        index.near_box(lo, hi, among);
        for (const auto& f : kDetours) {
          const double mid[3] = {lo[0] + f[0] * (hi[0] - lo[0]), lo[1] + f[1] * (hi[1] - lo[1]),
                                 lo[2] + f[2] * (hi[2] - lo[2])};
          const double* to_mid[1] = {mid};
          int to_mid_change;
          bool to_mid_ok;
          index.winding_changes(a, to_mid, 1, among, &to_mid_change, &to_mid_ok);
          if (!to_mid_ok) continue;
          const double* xs[9];
          for (int j = 0; j < nl; ++j) xs[j] = x[left[j]];
          int c2[9];
          bool ok2[9];
          index.winding_changes(mid, xs, nl, among, c2, ok2);
          int still = 0;
          for (int j = 0; j < nl; ++j)
            if (ok2[j]) {
              change[left[j]] = to_mid_change + c2[j];
              ok[left[j]] = true;
            } else {
              left[still++] = left[j];
            }
          nl = still;
          if (nl == 0) break;
        }
      }
      for (int k = 0; k < count; ++k)
        if (ok[k]) {
          f.w[slot[k]] = node_w[cn[from]] + change[k];
          f.ok[slot[k]] = 1;
        }
      // A point of the surface belongs to the body, as the closure of its
      // inside (its winding number is a half there, neither side's).
      for (int j = 0; j < nl; ++j)
        if (index.on_surface(x[left[j]], among)) {
          f.w[slot[left[j]]] = 1;
          f.ok[slot[left[j]]] = 2;
        }
    });
  };
  // Sets what `found` holds for todo[b, e), in the order of the round's
  // cells (the first cell that counted a node gives its label, whatever the
  // threads); returns whether anything was labelled, and adds to `next` the
  // cells whose centre is still unknown.
  auto take = [&](std::size_t b, std::size_t e, Pooled<Index>& next) {
    bool progress = false;
    for (std::size_t i = b; i < e; ++i) {
      const Index c = todo[i];
      const Found& f = found[i - b];
      auto cn = m.cell_nodes(c);
      for (std::size_t k = 0; k < cn.size(); ++k)
        if (f.ok[1 + k] && !known[cn[k]]) {
          node_w[cn[k]] = f.w[1 + k];
          known[cn[k]] = f.ok[1 + k];  // 2: labelled, but no origin for segments (each would meet the surface there)
          ++labelled;
          progress = true;
        }
      if (f.ok[0]) {
        out.cell_body[c] = f.w[0] >= 1 ? 0 : -1;
        ++labelled;
        progress = true;
      } else {
        next.push_back(c);
      }
    }
    return progress;
  };
  // The cut band is a cell or two thick: a few rounds reach it all. The cap
  // keeps a pathological chain of cut cells (one more per round) from
  // costing rounds x cells; what it leaves is queried.
  constexpr int kMaxRounds = 64;
  for (int round = 0; round < kMaxRounds && !todo.empty(); ++round) {
    if (owned) {
      tbb::parallel_for(std::size_t(0), todo.size(), [&](std::size_t i) {
        for (const Index n : m.cell_nodes(todo[i]))
          if (!known[n]) store(owner[n], INT32_MAX);
      });
      tbb::parallel_for(std::size_t(0), todo.size(), [&](std::size_t i) {
        if (origin(todo[i]) < 0) return;
        for (const Index n : m.cell_nodes(todo[i]))
          if (!known[n]) {
            std::atomic_ref<std::int32_t> o(owner[n]);
            for (std::int32_t was = o.load(std::memory_order_relaxed);
                 std::int32_t(i) < was && !o.compare_exchange_weak(was, std::int32_t(i));) {
            }
          }
      });
    }
    // Block by block, so that `found` stays small (48 bytes a cell: 48 MB
    // for the level-6 case's 1 M cut cells, at the mask's peak). A block
    // counts from what the blocks before it labelled: the labels it counts
    // are exact winding numbers, the same whichever known corner a segment
    // starts at (which segments meet an edge, and so which points are left
    // to a query, may change), and the blocks are fixed, not the threads'.
    Pooled<Index> next;
    bool progress = false;
    for (std::size_t b = 0; b < todo.size(); b += block) {
      const std::size_t e = std::min(todo.size(), b + block);
      count_crossings(b, e);
      progress = take(b, e, next) || progress;
    }
    if (!progress) break;
    todo = std::move(next);
  }
  // What the crossings left: winding queries (the tree built first, by all
  // threads, if there are any).
  // The cut cells whose centre is still unknown are the last round's list.
  const bool left = !todo.empty() || tbb::parallel_reduce(
                                         tbb::blocked_range<Index>(0, nn), false,
                                         [&](const tbb::blocked_range<Index>& r, bool any) {
                                           for (Index n = r.begin(); n < r.end() && !any; ++n)
                                             any = alone[n] && !known[n];
                                           return any;
                                         },
                                         [](bool a, bool b) { return a || b; });
  if (left) prepare();
  tbb::parallel_for(std::size_t(0), todo.size(), [&](std::size_t i) {
    const Vec3 p = cell_centroid(m, todo[i]);
    out.cell_body[todo[i]] = first_inside(p.data());
  });
  tbb::parallel_for(Index(0), nn, [&](Index n) {
    if (alone[n])
      out.node_body[n] = known[n] ? (node_w[n] >= 1 ? 0 : -1) : first_inside(m.point(n));
    else if (known[n])
      out.node_body[n] = node_w[n] >= 1 ? 0 : -1;  // a node of an uncut cell: its region's label
  });
  return labelled;
}

}  // namespace

namespace {

// `taken`, when the caller hands the adjacency over, is freed once the
// regions are joined, its last read.
Mask mask_of(const Mesh& m, const Interfaces& ifs, std::span<const BodyQueries> bodies, const MaskOptions& opt,
             const Adjacency* adj, Adjacency* taken) {
  using clock = std::chrono::steady_clock;
  const Index nc = m.num_cells(), nn = m.num_nodes();
  Mask out;
  std::atomic<Index> queries{0};
  // The winding trees not given, built on first use. Isolated: a thread
  // that waits in the build's own parallel loops must not take up another
  // query of this pass and wait on the same once_flag.
  std::vector<std::unique_ptr<WindingNumber>> built(bodies.size());
  const std::unique_ptr<std::once_flag[]> once(new std::once_flag[bodies.size()]);
  auto winding = [&](std::size_t b) -> const WindingNumber& {
    if (bodies[b].winding) return *bodies[b].winding;
    std::call_once(once[b], [&] {
      tbb::this_task_arena::isolate([&] {
        const BodyIndex& idx = *bodies[b].index;
        built[b] = bodies[b].surface ? std::make_unique<WindingNumber>(*bodies[b].surface)
                                     : std::make_unique<WindingNumber>(
                                           std::int32_t(idx.triangles()),
                                           [&](std::int32_t i) { return idx.triangle(i); });
      });
    });
    return *built[b];
  };
  // Built ahead of a pass that queries, so that the build has every thread
  // (within a parallel pass the threads that wait on the once_flag idle).
  auto prepare = [&] {
    for (std::size_t b = 0; b < bodies.size(); ++b) winding(b);
  };
  auto first_inside = [&](const double p[3]) {
    std::int32_t hit = -1;
    for (std::size_t b = 0; b < bodies.size() && hit < 0; ++b) {
      queries.fetch_add(1, std::memory_order_relaxed);
      if (winding(b).inside(p)) hit = std::int32_t(b);
    }
    return hit;
  };

  // 1. Cells the surface crosses (the exact test of the refinement).
  auto t0 = clock::now();
  for (const BodyQueries& b : bodies)
    IMMERSE_VERIFY(b.cut.empty() || b.cut.size() == std::size_t(nc), "a body's cut tests are of another mesh");
  Pooled<std::uint8_t> cut(nc, 0);
  tbb::parallel_for(tbb::blocked_range<Index>(0, nc, 512), [&](const tbb::blocked_range<Index>& r) {
    for (Index c = r.begin(); c < r.end(); ++c) {
      if (m.level[c] < opt.uncut_below) continue;
      for (const BodyQueries& b : bodies) {
        const std::uint8_t known = b.cut.empty() ? 0 : b.cut[c];
        if (known ? known == 2 : b.index->crosses(m, c, Criterion::Exact)) {
          cut[c] = 1;
          break;
        }
      }
    }
  });
  Pooled<Index> cut_cells = indices_where(nc, [&](Index c) { return cut[c] != 0; });
  out.cut_cells = Index(cut_cells.size());
  out.t_cut = opt.t_cut_before + since(t0);

  // 2. Winding numbers at cut cells' centres and nodes.
  t0 = clock::now();
  // When every surface is closed, a node of an uncut cell lies in that
  // cell's region (nothing of a surface meets the closed cell), where the
  // winding number is the region's: only nodes that cut cells alone touch
  // need a query, and no region can leak. Otherwise every node of a cut cell
  // is queried, for the leak check below.
  bool all_closed = !bodies.empty();
  for (const BodyQueries& b : bodies) all_closed = all_closed && b.closed;
  Pooled<std::uint8_t> node_done(nn, 0);
  tbb::parallel_for(std::size_t(0), cut_cells.size(), [&](std::size_t i) {
    for (Index n : m.cell_nodes(cut_cells[i])) store(node_done[n], std::uint8_t(1));
  });
  // On closed surfaces, the nodes of uncut cells are cleared (by
  // label_by_crossings, which labels them in the same pass, where it runs).
  auto clear_uncut_nodes = [&] {
    if (all_closed)
      tbb::parallel_for(Index(0), nc, [&](Index c) {
        if (!cut[c])
          for (Index n : m.cell_nodes(c)) store(node_done[n], std::uint8_t(0));
      });
  };
  auto query_cut_points = [&] {
    prepare();
    tbb::parallel_for(Index(0), nc, [&](Index c) {
      if (!cut[c]) return;
      const Vec3 p = cell_centroid(m, c);
      out.cell_body[c] = first_inside(p.data());
    });
    tbb::parallel_for(Index(0), nn, [&](Index n) {
      if (node_done[n]) out.node_body[n] = first_inside(m.point(n));
    });
  };
  // One closed body: the cut cells' points are labelled from the regions'
  // by crossings (label_by_crossings below), not queried.
  const bool by_crossings = all_closed && bodies.size() == 1;

  // 3. Regions of uncut cells, joined across conforming faces and interfaces.
  Regions reg(nc);
  if (adj) {
    // Faces within a chunk of cells first, each chunk by one thread alone;
    // then the faces between chunks, kept aside, by the atomic join. (Every
    // join by compare-and-swap took 14-27 ms of the 1-million-triangle
    // case's labels.) The roots are the regions' smallest cells either way.
    const Index chunk = std::max<Index>(Index(1) << 14, nc / 16 + 1);
    const Index nchunks = (nc + chunk - 1) / chunk;
    std::vector<std::vector<std::pair<Index, Index>>> across(nchunks);
    tbb::parallel_for(Index(0), nchunks, [&](Index k) {
      const Index c0 = k * chunk, c1 = std::min(nc, c0 + chunk);
      for (Index c = c0; c < c1; ++c)
        if (!cut[c])
          for (int f = 0; f < shape(m.type[c]).faces; ++f)
            if (const Index e = adj->at(c, f); e >= 0 && cf_cell(e) > c && !cut[cf_cell(e)]) {
              if (cf_cell(e) < c1)
                reg.join_alone(c, cf_cell(e));
              else
                across[k].emplace_back(c, cf_cell(e));
            }
    });
    tbb::parallel_for(Index(0), nchunks, [&](Index k) {
      for (const auto& [a, b] : across[k]) reg.join(a, b);
    });
  } else {
    const FaceMatch fm = match_faces(m, true);
    tbb::parallel_for(std::size_t(0), fm.pairs.size(), [&](std::size_t i) {
      const auto [a, b] = fm.pairs[i];
      if (!cut[cf_cell(a)] && !cut[cf_cell(b)]) reg.join(cf_cell(a), cf_cell(b));
    });
  }
  for (const InterfaceTable* t : ifs.all())
    tbb::parallel_for(std::size_t(0), t->size(), [&](std::size_t i) {
      const Index master = t->master_cell(i);
      if (cut[master]) return;
      for (int s = 0; s < t->slaves_per_row; ++s)
        if (const Index sc = t->slave_cell(i, s); !cut[sc]) reg.join(master, sc);
    });
  reg.flatten();
  // The labels' arrays are made once the adjacency, if taken, is gone.
  if (taken) *taken = Adjacency{};
  out.cell_body.assign(nc, -1);
  out.node_body.assign(nn, -1);
  if (!by_crossings) {
    clear_uncut_nodes();
    query_cut_points();
  }
  const Pooled<Index> seeds = indices_where(nc, [&](Index c) { return !cut[c] && reg.root(c) == c; });
  out.regions = Index(seeds.size());
  // With crossings to count, the seeds' winding numbers themselves (integers
  // on a closed surface), not only their labels: counted from outside the
  // body along an axis, else queried.
  Pooled<double> seed_w(by_crossings ? seeds.size() : 0);
  std::atomic<Index> seeds_counted{0};
  if (!by_crossings) prepare();
  tbb::parallel_for(std::size_t(0), seeds.size(), [&](std::size_t i) {
    const Vec3 p = cell_centroid(m, seeds[i]);
    if (!by_crossings) {
      out.cell_body[seeds[i]] = first_inside(p.data());
      return;
    }
    if (int w = 0; bodies[0].index->winding_from_outside(p.data(), w)) {
      seed_w[i] = w;
      seeds_counted.fetch_add(1, std::memory_order_relaxed);
    } else {
      queries.fetch_add(1, std::memory_order_relaxed);
      seed_w[i] = winding(0)(p.data());
    }
    out.cell_body[seeds[i]] = seed_w[i] >= 0.5 ? 0 : -1;  // as WindingNumber::inside
  });
  tbb::parallel_for(Index(0), nc, [&](Index c) {
    if (const Index r = reg.root(c); !cut[c] && r != c) out.cell_body[c] = out.cell_body[r];  // roots: written above
  });
  bool crossed = false;  // every node labelled by label_by_crossings
  if (by_crossings) {
    Pooled<std::int32_t> region_w(seeds.size());
    bool integers = true;
    for (std::size_t i = 0; i < seeds.size(); ++i) {
      region_w[i] = std::int32_t(std::lround(seed_w[i]));
      integers = integers && std::fabs(seed_w[i] - std::lround(seed_w[i])) < 0.25;
    }
    crossed = integers;
    if (crossed)
      out.crossing_points =
          seeds_counted.load() +
          label_by_crossings(m, cut, cut_cells, node_done, reg, seeds, region_w, *bodies[0].index,
                             std::max<std::size_t>(1, opt.crossing_block), out, prepare,
                             first_inside);
    else {
      clear_uncut_nodes();
      query_cut_points();
    }
  }
  // Check each region against the exact labels of the cut cells' nodes it
  // touches: they lie in the closure of its (uncut) cells, so they must agree.
  // They do on a closed surface; through a hole a region joins inside and
  // outside, and such a region is evaluated cell by cell instead. When every
  // surface is closed no such node touches an uncut cell (node_done holds
  // only the nodes that cut cells alone touch): nothing to check.
  Pooled<Index> redo;
  if (!all_closed) {
    Pooled<std::uint8_t> leaky(nc, 0);
    tbb::parallel_for(Index(0), nc, [&](Index c) {
      if (!cut[c])
        for (Index n : m.cell_nodes(c))
          if (node_done[n] && out.node_body[n] != out.cell_body[c]) store(leaky[reg.root(c)], std::uint8_t(1));
    });
    for (Index c = 0; c < nc; ++c)
      if (!cut[c] && leaky[reg.root(c)]) redo.push_back(c);
  }
  out.leaky_cells = Index(redo.size());
  if (!redo.empty()) prepare();
  tbb::parallel_for(std::size_t(0), redo.size(), [&](std::size_t i) {
    const Vec3 p = cell_centroid(m, redo[i]);
    out.cell_body[redo[i]] = first_inside(p.data());
  });
  Pooled<Index> redo_nodes;
  for (Index c : redo)
    for (Index n : m.cell_nodes(c))
      if (!node_done[n]) {
        node_done[n] = 1;
        redo_nodes.push_back(n);
      }
  tbb::parallel_for(std::size_t(0), redo_nodes.size(),
                    [&](std::size_t i) { out.node_body[redo_nodes[i]] = first_inside(m.point(redo_nodes[i])); });
  // A node no cut cell touches sees no surface nearby: its first cell's
  // label (they all agree; the first keeps it independent of the threads).
  // With crossings counted, each has its region's already.
  if (!crossed) {
    Pooled<Index> first(nn, nc);
    tbb::parallel_for(Index(0), nc, [&](Index c) {
      if (cut[c]) return;
      for (Index n : m.cell_nodes(c)) {
        if (node_done[n]) continue;
        std::atomic_ref<Index> f(first[n]);
        for (Index was = f.load(std::memory_order_relaxed); c < was && !f.compare_exchange_weak(was, c);) {
        }
      }
    });
    tbb::parallel_for(Index(0), nn, [&](Index n) {
      if (!node_done[n] && first[n] < nc) out.node_body[n] = out.cell_body[first[n]];
    });
  }
  out.cell_inside.resize(nc);
  out.node_inside.resize(nn);
  tbb::parallel_for(Index(0), nc, [&](Index c) { out.cell_inside[c] = out.cell_body[c] >= 0; });
  tbb::parallel_for(Index(0), nn, [&](Index n) { out.node_inside[n] = out.node_body[n] >= 0; });
  out.t_label = since(t0);
  out.winding_queries = queries.load();
  // What only the labels read goes before the distances' arrays.
  reg.release();
  Pooled<std::uint8_t>().swap(node_done);
  Pooled<Index>().swap(cut_cells);

  // 4. Solid fraction of the cut cells: sample points in the tetrahedra of
  //    the cell's fan decomposition (centroid to each face, quads fanned
  //    around their centre), the tet's centroid and the four points halfway
  //    from it to each vertex, weighted by the tet's volume.
  if (opt.solid_fraction) {
    t0 = clock::now();
    prepare();
    out.solid_fraction.resize(nc);
    tbb::parallel_for(Index(0), nc, [&](Index c) {
      if (!cut[c]) {
        out.solid_fraction[c] = out.cell_inside[c];
        return;
      }
      const Vec3 o = cell_centroid(m, c);
      double vin = 0, vall = 0;
      auto tet = [&](const double* a, const double* b, const double* d) {
        const double u[3] = {a[0] - o[0], a[1] - o[1], a[2] - o[2]}, v[3] = {b[0] - o[0], b[1] - o[1], b[2] - o[2]},
                     w[3] = {d[0] - o[0], d[1] - o[1], d[2] - o[2]};
        const double vol = std::fabs(u[0] * (v[1] * w[2] - v[2] * w[1]) - u[1] * (v[0] * w[2] - v[2] * w[0]) +
                                     u[2] * (v[0] * w[1] - v[1] * w[0])) / 6;
        const double* verts[4] = {o.data(), a, b, d};
        double g[3];
        for (int k = 0; k < 3; ++k) g[k] = (o[k] + a[k] + b[k] + d[k]) / 4;
        int hits = first_inside(g) >= 0;
        for (const double* x : verts) {
          const double q[3] = {0.5 * (g[0] + x[0]), 0.5 * (g[1] + x[1]), 0.5 * (g[2] + x[2])};
          hits += first_inside(q) >= 0;
        }
        vin += vol * hits / 5.0;
        vall += vol;
      };
      const ShapeDef& sh = shape(m.type[c]);
      Index fn[4];
      for (int f = 0; f < sh.faces; ++f) {
        const int k = face_nodes(m, c, f, fn);
        if (k == 3) {
          tet(m.point(fn[0]), m.point(fn[1]), m.point(fn[2]));
          continue;
        }
        double q[3] = {0, 0, 0};
        for (int j = 0; j < 4; ++j)
          for (int d = 0; d < 3; ++d) q[d] += m.point(fn[j])[d] / 4;
        for (int j = 0; j < 4; ++j) tet(q, m.point(fn[j]), m.point(fn[(j + 1) % 4]));
      }
      out.solid_fraction[c] = vall > 0 ? std::min(1.0, vin / vall) : out.cell_inside[c];
    });
    out.t_fraction = since(t0);
  }

  // 5. Signed distance: nearest surface of any body, sign from the mask.
  if (opt.distance && !bodies.empty()) {
    t0 = clock::now();
    auto dist = [&](const double p[3], bool inside) {
      double d = opt.cutoff;
      for (const BodyQueries& b : bodies) d = std::min(d, b.index->distance(p, d));
      return inside ? -d : d;
    };
    out.cell_distance.resize(nc);
    out.node_distance.resize(nn);
    tbb::parallel_for(Index(0), nc, [&](Index c) {
      const Vec3 p = cell_centroid(m, c);
      out.cell_distance[c] = dist(p.data(), out.cell_inside[c]);
    });
    tbb::parallel_for(Index(0), nn, [&](Index n) { out.node_distance[n] = dist(m.point(n), out.node_inside[n]); });
    out.t_distance = since(t0);
  }
  out.fraction_queries = queries.load() - out.winding_queries;
  return out;
}

}  // namespace

Mask compute_mask(const Mesh& m, const Interfaces& ifs, std::span<const BodyQueries> bodies,
                  const MaskOptions& opt, const Adjacency* adj) {
  return mask_of(m, ifs, bodies, opt, adj, nullptr);
}

Mask compute_mask(const Mesh& m, const Interfaces& ifs, std::span<const BodyQueries> bodies,
                  const MaskOptions& opt, Adjacency&& adj) {
  return mask_of(m, ifs, bodies, opt, adj.code.empty() ? nullptr : &adj, &adj);
}

}  // namespace immerse
