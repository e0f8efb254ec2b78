#include "refine/pipeline.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <chrono>
#include <cmath>

#include "core/error.hpp"
#include "core/memory.hpp"
#include "mesh/measures.hpp"
#include "refine/adjacency.hpp"
#include "refine/balance.hpp"
#include "refine/split.hpp"
#include "refine/triangle_lists.hpp"

namespace immerse {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

Index count(const std::vector<std::uint8_t>& f) {
  return tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, f.size()), Index(0),
      [&](const tbb::blocked_range<std::size_t>& r, Index s) {
        for (std::size_t i = r.begin(); i < r.end(); ++i) s += f[i] != 0;
        return s;
      },
      std::plus<Index>());
}

// Distance bands and the inside level: tested on every cell below their level
// (not only near the surface, nor only the cells queried for crossings),
// cheaply rejected by the bounded distance query.
bool in_band_or_inside(const Mesh& m, Index c, const BodyTarget& b) {
  const int l = m.level[c];
  bool want_inside = l < b.inside_level;
  double reach = -1;  // the largest band distance that still applies
  for (const Band& band : b.bands)
    if (l < band.level) reach = std::max(reach, band.distance);
  if (reach < 0 && !want_inside) return false;
  const Vec3 o = cell_centroid(m, c);
  if (want_inside && b.winding->inside(o.data())) return true;
  if (reach < 0) return false;
  // Conservative: a point of the cell is within reach when the centre is
  // within reach plus the cell's circumradius about its centre.
  double rad = 0;
  for (Index n : m.cell_nodes(c)) {
    const double* p = m.point(n);
    rad = std::max(rad, std::sqrt((p[0] - o[0]) * (p[0] - o[0]) + (p[1] - o[1]) * (p[1] - o[1]) + (p[2] - o[2]) * (p[2] - o[2])));
  }
  for (const Band& band : b.bands)
    if (l < band.level && b.index->within(o.data(), band.distance + rad)) return true;
  return false;
}

bool in_box(const Vec3& p, const BoxRegion& b) {
  for (int d = 0; d < 3; ++d)
    if (p[d] < b.lo[d] || p[d] > b.hi[d]) return false;
  return true;
}

constexpr Index kFlagChunk = 256;

// The cells that a body's surface can cross. A cell's box lies in its
// parent's (new nodes are means of the parent's corners), so a cell whose
// box, widened far past any rounding, stays clear of every body's box leaves
// its descendants out of the crossing queries. (The bands and the inside
// level are tested on every cell apart from these.)
std::vector<std::uint8_t> may_meet_bodies(const Mesh& m, std::span<const BodyTarget> bodies) {
  std::vector<std::uint8_t> near(m.num_cells(), 0);
  tbb::parallel_for(Index(0), m.num_cells(), [&](Index c) {
    double lo[3], hi[3];
    cell_bbox(m, c, lo, hi);
    double slack = 0;
    for (int d = 0; d < 3; ++d) slack = std::max(slack, 1e-9 * (hi[d] - lo[d] + std::fabs(lo[d]) + std::fabs(hi[d])));
    for (const BodyTarget& b : bodies)
      if (b.index->may_reach(lo, hi, slack)) {
        near[c] = 1;
        break;
      }
  });
  return near;
}

// Per cell of the split mesh, the value of the cell it came from.
std::vector<std::uint8_t> to_children(const std::vector<std::uint8_t>& v, const SplitMap& map) {
  std::vector<std::uint8_t> out(map.first[v.size()]);
  tbb::parallel_for(std::size_t(0), v.size(), [&](std::size_t c) {
    std::fill(out.begin() + map.first[c], out.begin() + map.first[c + 1], v[c]);
  });
  return out;
}

// The mask's cut test of the cells a split made at body b's level, from
// their parent's list (`lists`, in the new numbering), beside the pass that
// has the list at hand: cut[c] is 2 where b crosses cell c, 1 where it does
// not, 0 where this did not decide (the mask tests those). What earlier
// passes decided moves to the new numbering with the cells that did not
// split. The lists of cells at b's level are dropped after, before the
// interfaces (the pass's peak): no pass queries such a cell again.
void decide_cuts(const Mesh& now, std::span<const std::uint8_t> split, const SplitMap& map, const BodyTarget& b,
                 TriangleLists& lists, FillLater<std::uint8_t>& cut) {
  FillLater<std::uint8_t> next(now.num_cells());
  parallel_fill(next, std::uint8_t(0));
  if (!cut.empty())
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, split.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
      for (std::size_t c = r.begin(); c < r.end(); ++c)
        if (!split[c]) next[map.first[c]] = cut[c];
    });
  const auto& entries = lists.entries;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, entries.size(), 256), [&](const tbb::blocked_range<std::size_t>& r) {
    BodyIndex::Listed listed(*b.index);
    for (std::size_t e = r.begin(); e < r.end(); ++e) {
      const TriangleLists::Entry& en = entries[e];
      if (now.level[en.cell] < b.level) continue;
      listed.load(std::span<const std::int32_t>(lists.tri.data() + en.start, std::size_t(en.count)));
      for (Index c = en.cell; c < en.end(); ++c) next[c] = listed.crosses(now, c) ? 2 : 1;
    }
  });
  cut = std::move(next);
  // The others' lists, for the next pass, are copied out, so that the
  // decided cells' (most of them) are freed.
  TriangleLists left;
  std::size_t n = 0, ne = 0;
  for (const TriangleLists::Entry& en : entries)
    if (now.level[en.cell] < b.level) {
      n += std::size_t(en.count);
      ++ne;
    }
  if (ne) {
    left.entries.reserve(ne);
    left.tri.resize(n);
    n = 0;
    for (const TriangleLists::Entry& en : entries)
      if (now.level[en.cell] < b.level) {
        std::copy_n(lists.tri.begin() + en.start, en.count, left.tri.begin() + std::ptrdiff_t(n));
        left.entries.push_back({en.cell, std::uint32_t(n), en.count, en.cells});
        n += std::size_t(en.count);
      }
  }
  lists = std::move(left);
}

}  // namespace

void check_partition_cells(double cells, bool balance, const std::string& origin, const std::string& what) {
  // With the balance, slave codes bound the cells; without, 32-bit offsets
  // (kMaxConnectivity corners, eight a hexahedron).
  const Index max_cells = balance ? Adjacency::kMaxCells : kMaxConnectivity / 8;
  if (cells > double(max_cells))
    throw InputError(origin, what + " would make " + std::to_string(Index(cells)) +
                                 " cells, more than one partition holds (" + std::to_string(max_cells) + ")");
}

Interfaces build_interfaces(const Mesh& m, const Midpoints& mids, bool allow_open,
                            Index* open_count) {
  const FaceMatch fm = match_faces(m, false);
  IMMERSE_VERIFY(fm.overused.empty(), "a face is shared by more than two cells");
  std::vector<CellFace> open;
  Interfaces ifs = find_interfaces(m, fm, mids, &open);
  if (open_count) *open_count = Index(open.size());
  if (!allow_open && !open.empty())
    throw InternalError("cell " + std::to_string(cf_cell(open[0])) + " face " +
                        std::to_string(cf_face(open[0])) +
                        " is neither conforming, boundary nor part of an interface");
  return ifs;
}

namespace {

// Both refine()s, once the background's size is checked and, with balance,
// its adjacency is at hand. With balance, what lies across each face is
// kept through the splits and each pass's interfaces come from it;
// without, they are searched globally (faces more than a level apart fit no
// table). The input is conforming: no interfaces yet.
RefineResult refine_checked(Mesh mesh, Adjacency adjacency, std::span<const BodyTarget> bodies,
                            const RefineOptions& opt, const ProgressFn& progress) {
  RefineResult start;
  if (opt.balance) start.adjacency = std::move(adjacency);
  start.mesh = std::move(mesh);
  return refine_more(std::move(start), bodies, opt, progress);
}

}  // namespace

RefineResult refine(Mesh mesh, std::span<const BodyTarget> bodies, const RefineOptions& opt,
                    const ProgressFn& progress) {
  check_partition_cells(double(mesh.num_cells()), opt.balance, opt.origin, "the background");
  Adjacency adj;
  if (opt.balance) adj = conforming_adjacency(mesh);
  return refine_checked(std::move(mesh), std::move(adj), bodies, opt, progress);
}

RefineResult refine(Mesh mesh, Adjacency adjacency, std::span<const BodyTarget> bodies, const RefineOptions& opt,
                    const ProgressFn& progress) {
  check_partition_cells(double(mesh.num_cells()), opt.balance, opt.origin, "the background");
  IMMERSE_VERIFY(!opt.balance || adjacency.code.size() == std::size_t(mesh.num_cells()) * kMaxFaces,
                 "the adjacency given is of another mesh");
  return refine_checked(std::move(mesh), std::move(adjacency), bodies, opt, progress);
}

RefineResult refine_more(RefineResult done, std::span<const BodyTarget> bodies, const RefineOptions& opt,
                         const ProgressFn& progress) {
  using clock = std::chrono::steady_clock;
  RefineResult res;
  if (std::any_of(bodies.begin(), bodies.end(), [](const BodyTarget& b) { return b.cut_for_mask; })) {
    res.body_cut.resize(bodies.size());
    res.t_body_cut.assign(bodies.size(), 0.0);
  }
  res.passes = std::move(done.passes);
  res.unbalanced_faces = done.unbalanced_faces;
  Mesh mesh = std::move(done.mesh);
  Midpoints mids = std::move(done.midpoints);
  Interfaces ifs = std::move(done.interfaces);
  Adjacency adj = std::move(done.adjacency);
  IMMERSE_VERIFY(!opt.balance || adj.code.size() == std::size_t(mesh.num_cells()) * kMaxFaces,
                 "a refinement continued with the balance needs the adjacency it kept");
  int pass = int(res.passes.size());

  // One pass after flagging: balance, split, interfaces. Returns the split map.
  // `balanced(flag)` runs after the balance, before the split (timed with
  // the balance); `made(now, map)` after the split, before the interfaces
  // (the pass's peak), on the new cells.
  auto finish_pass = [&](PassReport& rep, std::vector<std::uint8_t>& flag, auto&& balanced, auto&& made) {
    auto t0 = clock::now();
    if (opt.balance) rep.balanced = balance_flags(ifs, flag);
    balanced(flag);
    rep.t_balance = seconds_since(t0);
    // The memory guard: the cell count after this split is known exactly.
    {
      const auto& splits = split_tables(opt.split);
      double cells = 0, nodes = double(mesh.num_nodes());  // nodes: an upper bound, shared ones counted per cell
      for (Index c = 0; c < mesh.num_cells(); ++c)
        if (flag[c]) {
          cells += splits[static_cast<int>(mesh.type[c])].children;
          nodes += splits[static_cast<int>(mesh.type[c])].new_nodes;
        } else {
          cells += 1;
        }
      check_memory(cells, opt.memory_limit, opt.origin, "refinement pass " + std::to_string(rep.pass));
      check_partition_cells(cells, opt.balance, opt.origin, "refinement pass " + std::to_string(rep.pass));
      if (nodes > double(kMaxNodes))
        throw InputError(opt.origin, "refinement pass " + std::to_string(rep.pass) + " could make up to " +
                                         std::to_string(Index(nodes)) + " nodes, more than one partition holds (" +
                                         std::to_string(kMaxNodes) + ")");
    }
    if (progress) progress("pass " + std::to_string(rep.pass) + " split", 0.5);
    t0 = clock::now();
    SplitMap map;
    // With the balance the interface rows hold every node a split looks up
    // by key: the maps are made from them for the split alone, and dropped
    // inside it before its peak (the edge map was 64 of the level-6 case's
    // 592 MiB at the update, with the entries of every pass).
    if (opt.balance) mids = midpoints_of_masters(ifs);
    Mesh now = split_cells_from(mesh, flag, mids, &map, opt.split,
                                opt.balance ? SplitMaps::Dropped : SplitMaps::Kept);
    // The peak of a pass comes next, with both meshes and adjacencies alive:
    // the old cells go now (the adjacency update reads them from their
    // children; the coordinates moved to the new mesh).
    mesh = Mesh();
    rep.t_split = seconds_since(t0);
    rep.cells = now.num_cells();
    made(now, map);
    if (progress) progress("pass " + std::to_string(rep.pass) + " interfaces", 0.8);
    t0 = clock::now();
    if (opt.balance) {
      Adjacency next;
      Interfaces nifs;
      update_adjacency(adj, ifs, flag, map, now, opt.split, next, nifs);
      adj = std::move(next);
      ifs = std::move(nifs);
      mesh = std::move(now);
    } else {
      mesh = std::move(now);
      ifs = build_interfaces(mesh, mids, true, &res.unbalanced_faces);
    }
    rep.t_interfaces = seconds_since(t0);
    res.passes.push_back(rep);
    return map;
  };

  // Which cells the body passes query for crossings at all, carried through
  // the box passes to the cells they make.
  std::vector<std::uint8_t> near;
  if (!bodies.empty()) near = may_meet_bodies(mesh, bodies);
  // Box passes: a cell is in a box when its centroid is.
  int bmax = 0;
  for (const BoxRegion& b : opt.boxes) bmax = std::max(bmax, b.level);
  for (int b = 1; b <= bmax; ++b) {
    PassReport rep;
    rep.pass = ++pass;
    rep.stage = "box";
    if (progress) progress("pass " + std::to_string(pass) + " box flags", 0.0);
    auto t0 = clock::now();
    std::vector<std::uint8_t> flag(mesh.num_cells(), 0);
    tbb::parallel_for(Index(0), mesh.num_cells(), [&](Index c) {
      const Vec3 p = cell_centroid(mesh, c);
      for (const BoxRegion& box : opt.boxes)
        if (mesh.level[c] < box.level && in_box(p, box)) {
          flag[c] = 1;
          break;
        }
    });
    rep.candidates = mesh.num_cells();
    rep.flagged = count(flag);
    rep.t_flag = seconds_since(t0);
    if (rep.flagged == 0) {  // levels did not change: later passes flag nothing either
      --pass;
      break;
    }
    const SplitMap map = finish_pass(rep, flag, [](const std::vector<std::uint8_t>&) {}, [](const Mesh&, const SplitMap&) {});
    if (!near.empty()) near = to_children(near, map);
  }

  // Body passes. Only cells that can still cross a body are queried: at
  // first those whose input cell's box meets a body's, then the children of
  // the cells split in the pass before, the balance's too: where faces are
  // not planar (distorted hexahedra) a child can cross a surface its parent
  // does not.
  std::vector<std::uint8_t> candidate = std::move(near);
  // Per body, the triangles that can touch each cell (none known at first).
  std::vector<TriangleLists> lists(bodies.size());
  // Every pass splits cells below the highest level asked for, so the passes
  // end (no fixed count: late balance splits can need one more).
  while (!bodies.empty()) {
    PassReport rep;
    rep.pass = ++pass;
    rep.stage = "body";
    if (progress) progress("pass " + std::to_string(pass) + " body flags", 0.0);
    auto t0 = clock::now();
    const Index nc = mesh.num_cells();
    std::vector<std::uint8_t> flag(nc, 0);
    // Fixed chunks, so that the lists come out the same for any thread count.
    const Index nchunks = (nc + kFlagChunk - 1) / kFlagChunk;
    std::vector<std::vector<TriangleLists::Part>> found(bodies.size(), std::vector<TriangleLists::Part>(nchunks));
    tbb::parallel_for(Index(0), nchunks, [&](Index k) {
      std::vector<TriangleLists::Reader> readers;
      for (const TriangleLists& l : lists) readers.emplace_back(l, k * kFlagChunk);
      for (Index c = k * kFlagChunk; c < std::min(nc, (k + 1) * kFlagChunk); ++c) {
        bool f = false;
        for (std::size_t i = 0; i < bodies.size(); ++i) {
          const BodyTarget& b = bodies[i];
          if (!candidate[c] || mesh.level[c] >= b.level) continue;
          std::span<const std::int32_t> among;
          const bool known = readers[i].find(c, among);
          TriangleLists::Part& part = found[i][k];
          const Index s0 = Index(part.tri.size());
          const bool crossed = b.index->crosses(mesh, c, opt.criterion, known ? &among : nullptr, part.tri);
          f |= crossed;
          // Its children are queried next pass, or, at the body's level, by
          // the mask's cut test (decide_cuts): there only a crossed cell's,
          // which splits (a cell that splits for the balance has no list,
          // and the mask walks the tree for its children).
          if (mesh.level[c] + 1 < b.level || (b.cut_for_mask && crossed))
            part.add(c, s0);
          else
            part.tri.resize(std::size_t(s0));
        }
        for (std::size_t i = 0; i < bodies.size() && !f; ++i) f = in_band_or_inside(mesh, c, bodies[i]);
        flag[c] = f;
      }
    });
    std::vector<TriangleLists> next;
    for (std::size_t i = 0; i < bodies.size(); ++i) next.push_back(TriangleLists::join(found[i]));
    found.clear();
    rep.candidates = count(candidate);
    rep.flagged = count(flag);
    rep.t_flag = seconds_since(t0);
    if (rep.flagged == 0) {
      --pass;
      break;
    }
    // This pass's lists and candidates are used: freed before the split.
    for (TriangleLists& l : lists) l = TriangleLists{};
    std::vector<std::uint8_t>().swap(candidate);
    const SplitMap map = finish_pass(
        rep, flag,
        [&](const std::vector<std::uint8_t>& split) {  // with the balance's
          for (std::size_t i = 0; i < bodies.size(); ++i)
            next[i].add_missing(mesh, split, *bodies[i].index, bodies[i].level, kFlagChunk);
        },
        [&](const Mesh& now, const SplitMap& made) {
          for (std::size_t i = 0; i < bodies.size(); ++i) {
            lists[i] = std::move(next[i]).to_children(flag, made);
            if (bodies[i].cut_for_mask) {
              const auto t1 = clock::now();
              decide_cuts(now, flag, made, bodies[i], lists[i], res.body_cut[i]);
              res.t_body_cut[i] += seconds_since(t1);
            }
          }
        });
    candidate = to_children(flag, map);  // the children of the split cells
  }
  if (progress) progress("done", 1.0);
  res.mesh = std::move(mesh);
  res.interfaces = std::move(ifs);
  res.midpoints = std::move(mids);
  res.adjacency = std::move(adj);
  return res;
}

}  // namespace immerse
