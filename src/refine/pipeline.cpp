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
// (not only near the surface), cheaply rejected by the bounded distance query.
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

}  // namespace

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

RefineResult refine(Mesh mesh, std::span<const BodyTarget> bodies, const RefineOptions& opt,
                    const ProgressFn& progress) {
  using clock = std::chrono::steady_clock;
  RefineResult res;
  Midpoints mids;
  Interfaces ifs;  // the input is conforming: no interfaces yet
  // With balance, what lies across each face is kept through the splits and
  // each pass's interfaces come from it; without, they are searched globally
  // (faces more than a level apart fit no table).
  Adjacency adj;
  if (opt.balance) adj = conforming_adjacency(mesh);
  int pass = 0;

  // One pass after flagging: balance, split, interfaces. Returns the split map.
  auto finish_pass = [&](PassReport& rep, std::vector<std::uint8_t>& flag) {
    auto t0 = clock::now();
    if (opt.balance) rep.balanced = balance_flags(ifs, flag);
    rep.t_balance = seconds_since(t0);
    // The memory guard: the cell count after this split is known exactly.
    {
      const auto& splits = split_tables(opt.split);
      double cells = 0;
      for (Index c = 0; c < mesh.num_cells(); ++c)
        cells += flag[c] ? splits[static_cast<int>(mesh.type[c])].children : 1;
      check_memory(cells, opt.memory_limit, opt.origin, "refinement pass " + std::to_string(rep.pass));
    }
    if (progress) progress("pass " + std::to_string(rep.pass) + " split", 0.5);
    t0 = clock::now();
    SplitMap map;
    Mesh now = split_cells_from(mesh, flag, mids, &map, opt.split);
    rep.t_split = seconds_since(t0);
    rep.cells = now.num_cells();
    if (progress) progress("pass " + std::to_string(rep.pass) + " interfaces", 0.8);
    t0 = clock::now();
    if (opt.balance) {
      Adjacency next;
      Interfaces nifs;
      update_adjacency(mesh, adj, ifs, flag, map, now, opt.split, mids, next, nifs);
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
    finish_pass(rep, flag);
  }

  // Body passes. Only cells that can still cross a body are queried: at
  // first all, then the children of the cells split in the pass before,
  // the balance's too: where faces are not planar (distorted hexahedra) a
  // child can cross a surface its parent does not.
  std::vector<std::uint8_t> candidate(mesh.num_cells(), 1);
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
    tbb::parallel_for(tbb::blocked_range<Index>(0, nc, 256), [&](const tbb::blocked_range<Index>& r) {
      for (Index c = r.begin(); c < r.end(); ++c) {
        for (const BodyTarget& b : bodies)
          if ((candidate[c] && mesh.level[c] < b.level && b.index->crosses(mesh, c, opt.criterion)) ||
              in_band_or_inside(mesh, c, b)) {
            flag[c] = 1;
            break;
          }
      }
    });
    rep.candidates = count(candidate);
    rep.flagged = count(flag);
    rep.t_flag = seconds_since(t0);
    if (rep.flagged == 0) {
      --pass;
      break;
    }
    const SplitMap map = finish_pass(rep, flag);  // flag now includes the balance's
    candidate.assign(mesh.num_cells(), 0);
    for (Index c = 0; c < nc; ++c)
      if (flag[c])
        std::fill(candidate.begin() + map.first[c], candidate.begin() + map.first[c + 1], 1);
  }
  if (progress) progress("done", 1.0);
  res.mesh = std::move(mesh);
  res.interfaces = std::move(ifs);
  res.midpoints = std::move(mids);
  res.adjacency = std::move(adj);
  return res;
}

}  // namespace immerse
