#include "support/case_check.hpp"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <map>

#include "mesh/measures.hpp"
#include "refine/adjacency.hpp"
#include "support/cell_location.hpp"
#include "support/fixtures.hpp"
#include "support/invariants.hpp"

namespace immerse::test {
namespace {

std::string str(double v) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", v);
  return b;
}

// What the analytic bodies say at p, where that is certain: `far` when p is
// farther than twice their triangulation error from every surface.
struct Truth {
  bool far = true;
  int body = -1;         // first body containing p
  double distance = 0;   // signed, to the nearest surface
  double tolerance = 0;  // on the distance
  bool exact = true;     // every body gives a true distance
};

Truth truth_at(const std::vector<AnalyticBody>& bodies, const double p[3], double eps) {
  Truth t;
  t.distance = INFINITY;
  for (std::size_t i = 0; i < bodies.size(); ++i) {
    const double s = bodies[i].sdf(p);
    t.far = t.far && std::fabs(s) > 2 * bodies[i].err + eps;
    if (s < 0 && t.body < 0) t.body = int(i);
    t.distance = std::min(t.distance, std::fabs(s));
    t.tolerance = std::max(t.tolerance, 2 * bodies[i].err + eps);
    t.exact = t.exact && bodies[i].exact_distance();
  }
  if (t.body >= 0) t.distance = -t.distance;
  return t;
}

double circumradius(const Mesh& m, Index c, const Vec3& o) {
  double r = 0;
  for (Index n : m.cell_nodes(c)) {
    const double* p = m.point(n);
    r = std::max(r, std::hypot(p[0] - o[0], p[1] - o[1], p[2] - o[2]));
  }
  return r;
}

}  // namespace

CaseRun run_case(const RandomCase& c, const std::string& dir) {
  CaseRun r;
  r.input = make_hybrid_mesh(c.mesh, dir);
  if (c.distort > 0) distort_keeping_jacobians(r.input, c.distort, c.distort_seed);
  std::vector<BodyTarget> targets;
  for (const BodySpec& s : c.bodies) {
    r.bodies.push_back(make_body(s));
    r.indices.push_back(std::make_unique<BodyIndex>(r.bodies.back().surface));
    r.windings.push_back(std::make_unique<WindingNumber>(r.bodies.back().surface));
    targets.push_back({body_kind_name(s.kind), r.indices.back().get(), s.level});
  }
  RefineOptions opt;
  opt.criterion = c.criterion;
  for (const BoxSpec& b : c.boxes) opt.boxes.push_back({b.lo, b.hi, b.level});
  r.result = refine(r.input, targets, opt);
  std::vector<BodyQueries> q;
  for (std::size_t i = 0; i < r.bodies.size(); ++i) {
    q.push_back({r.indices[i].get(), r.windings[i].get()});
  }
  MaskOptions mo;
  mo.solid_fraction = c.solid_fraction;
  r.mask = compute_mask(r.result.mesh, r.result.interfaces, q, mo);
  return r;
}

std::vector<std::string> check_case(const RandomCase& c, const CaseRun& r) {
  std::vector<std::string> bad;
  auto fail = [&](const std::string& s) {
    if (bad.size() < 30) bad.push_back(s);
  };
  const Mesh& in = r.input;
  const Mesh& out = r.result.mesh;

  // Faces closed, balance, interface numbering, hanging nodes, volumes > 0.
  for (const std::string& s : check_mesh(out, r.result.interfaces)) fail(s);

  // The adjacency kept through the splits is the one a face search and the
  // tables give (the polyMesh writer and the mask rely on it).
  if (!r.result.adjacency.code.empty()) {
    const Adjacency found = adjacency_of(out, r.result.interfaces);
    const auto& kept = r.result.adjacency.code;
    for (std::size_t i = 0; i < kept.size(); ++i)
      if (kept[i] != found.code[i]) {
        fail("kept adjacency differs from the searched one at cell " + std::to_string(i / kMaxFaces) + " face " +
             std::to_string(i % kMaxFaces) + ": " + std::to_string(kept[i]) + " vs " + std::to_string(found.code[i]));
        break;
      }
  }

  // Every node made once: a split that failed to find a node by key (the
  // maps rebuilt from the interface rows must hold every node a split looks
  // up) would make it again at the same place. Positions rounded to a grid
  // far finer than any cell.
  {
    double extent = 0;
    for (double s : c.mesh.size) extent = std::max(extent, s);
    const double q = 1e-9 * extent;
    std::vector<std::array<long long, 4>> at(std::size_t(out.num_nodes()));
    for (Index n = 0; n < out.num_nodes(); ++n)
      at[n] = {std::llround(out.point(n)[0] / q), std::llround(out.point(n)[1] / q), std::llround(out.point(n)[2] / q), n};
    std::sort(at.begin(), at.end());
    for (std::size_t i = 1; i < at.size(); ++i)
      if (at[i][0] == at[i - 1][0] && at[i][1] == at[i - 1][1] && at[i][2] == at[i - 1][2]) {
        fail("nodes " + std::to_string(at[i - 1][3]) + " and " + std::to_string(at[i][3]) + " are at one place");
        break;
      }
  }

  // Volume, in total and per input cell; boundary area per tag; roots contiguous.
  // Round-off is relative to a cell's size cubed, not to its volume (slivers).
  std::map<Index, double> v0, v1, size3;
  for (Index k = 0; k < in.num_cells(); ++k) {
    v0[in.root[k]] += cell_volume(in, k);
    double lo[3], hi[3];
    cell_bbox(in, k, lo, hi);
    size3[in.root[k]] = std::pow(std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]}), 3);
  }
  for (Index k = 0; k < out.num_cells(); ++k) v1[out.root[k]] += cell_volume(out, k);
  const double t0 = total_volume(in), t1 = total_volume(out);
  if (!(std::fabs(t1 - t0) <= 1e-12 * t0)) fail("total volume " + str(t1) + " != " + str(t0));
  if (v0.size() != v1.size()) fail("roots: " + std::to_string(v1.size()) + " after, " + std::to_string(v0.size()) + " before");
  for (const auto& [root, v] : v0)
    if (!(std::fabs(v1[root] - v) <= 1e-12 * (v + size3[root]))) fail("root " + std::to_string(root) + " volume " + str(v1[root]) + " != " + str(v));
  Index runs = out.num_cells() > 0;
  for (Index k = 1; k < out.num_cells(); ++k) runs += out.root[k] != out.root[k - 1];
  if (runs != Index(v0.size())) fail("descendants of an input cell are not contiguous");
  const auto a0 = boundary_area_by_tag(in), a1 = boundary_area_by_tag(out);
  if (a0.size() != a1.size()) fail("boundary tags changed");
  for (std::size_t i = 0; i < std::min(a0.size(), a1.size()); ++i)
    if (a0[i].first != a1[i].first || !(std::fabs(a1[i].second - a0[i].second) <= 1e-12 * a0[i].second))
      fail("boundary area of tag " + std::to_string(a0[i].first) + " changed");

  // Levels: none above the highest asked for; every crossed cell at its
  // body's level, by the exact test over every cell and by brute-force
  // location of surface samples.
  int lmax = 0;
  for (const BoxSpec& b : c.boxes) lmax = std::max(lmax, b.level);
  for (const BodySpec& b : c.bodies) lmax = std::max(lmax, b.level);
  for (Index k = 0; k < out.num_cells(); ++k)
    if (out.level[k] < 0 || out.level[k] > lmax) {
      fail("cell " + std::to_string(k) + " at level " + std::to_string(out.level[k]) + ", highest asked " + std::to_string(lmax));
      break;
    }
  for (std::size_t i = 0; i < r.bodies.size(); ++i) {
    const int want = c.bodies[i].level;
    for (Index k = 0; k < out.num_cells(); ++k)
      if (out.level[k] < want && r.indices[i]->crosses(out, k, c.criterion)) {
        fail("body " + std::to_string(i) + " crosses cell " + std::to_string(k) + " at level " + std::to_string(out.level[k]) + " < " + std::to_string(want));
        break;
      }
    const LevelSamples s = sample_surface_levels(out, r.bodies[i].surface, want, 300, 17 + unsigned(i));
    if (s.below > 0) fail("body " + std::to_string(i) + ": " + s.first);
  }

  // Mask, distance and solid fraction against the analytic bodies, away from
  // the surfaces.
  const Mask& mk = r.mask;
  const std::size_t nc = out.num_cells(), nn = out.num_nodes();
  const std::size_t nd = r.bodies.empty() ? 0 : 1;  // no body, no distance
  if (mk.cell_inside.size() != nc || mk.cell_body.size() != nc || mk.node_inside.size() != nn ||
      mk.node_body.size() != nn || mk.solid_fraction.size() != (c.solid_fraction ? nc : 0) || mk.cell_distance.size() != nd * nc ||
      mk.node_distance.size() != nd * nn) {
    fail("mask arrays have the wrong sizes");
    return bad;
  }
  double scale = 0;
  for (double s : c.mesh.size) scale = std::max(scale, s);
  const double eps = 1e-9 * scale;
  auto check_point = [&](const std::string& what, const double* p, bool inside, int body, double dist) {
    if (inside != (body >= 0) || (inside ? dist > 0 : dist < 0)) fail(what + ": inside, body and distance sign disagree");
    if (r.bodies.empty()) {
      if (inside) fail(what + " is inside, with no body");
      return;
    }
    const Truth t = truth_at(r.bodies, p, eps);
    if (!t.far) return;
    if (body != t.body) fail(what + " is in body " + std::to_string(body) + ", analytically " + std::to_string(t.body));
    if (t.exact && !(std::fabs(dist - t.distance) <= t.tolerance))
      fail(what + " distance " + str(dist) + ", analytically " + str(t.distance));
  };
  for (Index k = 0; k < out.num_cells(); ++k) {
    const Vec3 o = cell_centroid(out, k);
    check_point("cell " + std::to_string(k), o.data(), mk.cell_inside[k], mk.cell_body[k], nd ? mk.cell_distance[k] : 0);
    if (!c.solid_fraction) continue;
    const double f = mk.solid_fraction[k];
    if (!(f >= 0 && f <= 1)) fail("cell " + std::to_string(k) + " solid fraction " + str(f));
    // A cell farther from every surface than its size is uncut: 0 or 1.
    const Truth t = truth_at(r.bodies, o.data(), eps + circumradius(out, k, o));
    if (t.far && f != (t.body >= 0 ? 1.0 : 0.0)) fail("uncut cell " + std::to_string(k) + " solid fraction " + str(f));
  }
  for (Index n = 0; n < out.num_nodes(); ++n)
    check_point("node " + std::to_string(n), out.point(n), mk.node_inside[n], mk.node_body[n], nd ? mk.node_distance[n] : 0);
  return bad;
}

CaseOutcome try_case(const RandomCase& c) {
  CaseOutcome o;
  const auto t0 = std::chrono::steady_clock::now();
  try {
    TempDir dir;
    const CaseRun r = run_case(c, dir.path);
    o.cells_in = r.input.num_cells();
    o.cells_out = r.result.mesh.num_cells();
    o.violations = check_case(c, r);
  } catch (const std::exception& e) {
    o.violations.push_back(std::string("exception: ") + e.what());
  }
  o.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return o;
}

}  // namespace immerse::test
