#include "geometry/body_index.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>
#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <vector>

#include "geometry/distance_tree.hpp"
#include "geometry/orientation.hpp"
#include "geometry/triangle_tetra.hpp"
#include "mesh/measures.hpp"

namespace immerse {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Tetra = K::Tetrahedron_3;

namespace {
// The surface's triangles as CGAL's, made from the tree's copy when a
// predicate needs one: the surface is held once, in the tree.
struct Tris {
  const DistanceTree& tree;
  Triangle operator[](std::int32_t id) const { return of(tree.triangle(id).data()); }
  // From its 9 coordinates, as the tree's walks hand them over (no lookup
  // of the id's place).
  static Triangle of(const double* t) {
    return Triangle(Point(t[0], t[1], t[2]), Point(t[3], t[4], t[5]), Point(t[6], t[7], t[8]));
  }
  std::size_t size() const { return tree.triangles(); }
  bool empty() const { return size() == 0; }
};
}  // namespace

struct BodyIndex::Impl {
  // Every walk: the box walks of the crossing tests and the distances.
  DistanceTree tree;
  Tris tris{tree};  // the exact predicates' operands
  // The surface's box: most cells of a first pass lie outside it, and this
  // test is cheaper than the tree's own start.
  CGAL::Bbox_3 bbox;
  explicit Impl(const Surface& s) : tree(s) {}
};

BodyIndex::BodyIndex(const Surface& s) : impl_(std::make_unique<Impl>(s)) {
  using Box = std::array<double, 6>;  // lo, hi
  const Box none{INFINITY, INFINITY, INFINITY, -INFINITY, -INFINITY, -INFINITY};
  const Box b = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, s.tri.size() / 3), none,
      [&](const tbb::blocked_range<std::size_t>& r, Box x) {
        for (std::size_t v = r.begin(); v < r.end(); ++v)
          for (int d = 0; d < 3; ++d) {
            x[d] = std::min(x[d], s.tri[3 * v + d]);
            x[3 + d] = std::max(x[3 + d], s.tri[3 * v + d]);
          }
        return x;
      },
      [](Box x, const Box& y) {
        for (int d = 0; d < 3; ++d) {
          x[d] = std::min(x[d], y[d]);
          x[3 + d] = std::max(x[3 + d], y[3 + d]);
        }
        return x;
      });
  if (!s.tri.empty()) impl_->bbox = CGAL::Bbox_3(b[0], b[1], b[2], b[3], b[4], b[5]);
}
BodyIndex::~BodyIndex() = default;
BodyIndex::BodyIndex(BodyIndex&&) noexcept = default;
BodyIndex& BodyIndex::operator=(BodyIndex&&) noexcept = default;

std::size_t BodyIndex::triangles() const { return impl_->tris.size(); }

std::array<double, 9> BodyIndex::triangle(std::int32_t id) const { return impl_->tree.triangle(id); }

const DistanceTree& BodyIndex::distance_tree() const { return impl_->tree; }

double BodyIndex::distance(const double p[3], double cutoff) const {
  const DistanceTree::Nearest n = impl_->tree.nearest(p, cutoff * cutoff);
  return n.tri < 0 ? cutoff : std::min(cutoff, std::sqrt(n.d2));
}

bool BodyIndex::within(const double p[3], double r) const {
  // Widened by the rounding of the computed distances: true whenever the
  // surface comes within r, and perhaps when it comes within r + rounding.
  const DistanceTree& t = impl_->tree;
  const double reach = r + t.rounding(r);
  return t.nearest(p, std::nextafter(reach * reach, INFINITY)).tri >= 0;
}

namespace {

// True when the cell is exactly its own bounding box (an axis-aligned
// hexahedron, as in a Cartesian background): then the box test is exact.
bool is_axis_aligned_box(const Mesh& m, Index c, const double lo[3], const double hi[3]) {
  if (m.type[c] != CellType::Hex) return false;
  auto cn = m.cell_nodes(c);
  // Accept any of the orientations a Cartesian generator produces by checking
  // that every corner is a bbox corner and all 8 are distinct.
  int seen = 0;
  for (int k = 0; k < 8; ++k) {
    const double* p = m.point(cn[k]);
    int bits = 0;
    for (int d = 0; d < 3; ++d) {
      if (p[d] == lo[d]) continue;
      if (p[d] != hi[d]) return false;
      bits |= 1 << d;
    }
    seen |= 1 << bits;
  }
  return seen == 0xff;
}

// CGAL::orientation(t0, t1, t2, p) for many p: the sign of
// det[t1 - t0, t2 - t0, p - t0] in doubles where it is certain
// (orientation_in_doubles), CGAL's exact predicate otherwise. Cheaper than
// CGAL's interval filter, which the profile of the hybrid case showed at an
// eighth of the run.
struct PlaneSide {
  const double* t;    // the triangle's 9 coordinates
  double u[3], v[3];  // t1 - t0, t2 - t0
  bool tiny;          // u or v has a tiny component: every sign to CGAL
  explicit PlaneSide(const double* tri) : t(tri) {
    for (int d = 0; d < 3; ++d) {
      u[d] = t[3 + d] - t[d];
      v[d] = t[6 + d] - t[d];
    }
    tiny = has_tiny(u) | has_tiny(v);
  }
  CGAL::Orientation operator()(const double p[3]) const {
    const double w[3] = {p[0] - t[0], p[1] - t[1], p[2] - t[2]};
    CGAL::Orientation o;
    if (!(tiny | has_tiny(w)) && orientation_in_doubles(u, v, w, o)) return o;
    return CGAL::orientation(Point(t[0], t[1], t[2]), Point(t[3], t[4], t[5]), Point(t[6], t[7], t[8]),
                             Point(p[0], p[1], p[2]));
  }
};

// The cell's volume as tetrahedra: a fan from the centroid to each face,
// quadrilaterals fanned around their centre. Neighbours fan a shared face the
// same way, so the union over cells leaves no gap.
struct CellFan {
  // The points the tetrahedra are made of: the centroid (every one's apex),
  // the corners, then the centre of each quadrilateral face.
  static constexpr int kMaxPoints = 1 + 8 + 6;
  Point pt[kMaxPoints];
  int face[6][4], size[6], centre[6];  // each face's corners and centre, as indices into pt
  int faces = 0, points = 0;

  CellFan(const Mesh& m, Index c) {
    const Vec3 g = cell_centroid(m, c);
    pt[0] = Point(g[0], g[1], g[2]);
    auto cn = m.cell_nodes(c);
    for (std::size_t k = 0; k < cn.size(); ++k) {
      const double* p = m.point(cn[k]);
      pt[1 + k] = Point(p[0], p[1], p[2]);
    }
    points = 1 + int(cn.size());
    faces = shape(m.type[c]).faces;
    Index fn[4];
    for (int f = 0; f < faces; ++f) {
      size[f] = face_nodes(m, c, f, fn);
      for (int k = 0; k < size[f]; ++k) face[f][k] = 1 + int(std::find(cn.begin(), cn.end(), fn[k]) - cn.begin());
      if (size[f] == 4) {
        double q[3] = {0, 0, 0};
        for (int k = 0; k < 4; ++k)
          for (int d = 0; d < 3; ++d) q[d] += m.xyz[3 * fn[k] + d] / 4;
        centre[f] = points;
        pt[points++] = Point(q[0], q[1], q[2]);
      }
    }
  }

  // The side of every point against the triangle's plane (exact); true when
  // all lie strictly on one side: then the triangle meets no tetrahedron.
  bool sides(const double* t, std::int8_t* side) const {
    const PlaneSide plane(t);
    bool one = true;
    for (int k = 0; k < points; ++k) {
      const double p[3] = {pt[k][0], pt[k][1], pt[k][2]};
      side[k] = std::int8_t(plane(p));
      one = one && side[k] != 0 && side[k] == side[0];
    }
    return one;
  }

  // fn(a, b, c, d) over the tetrahedra, as indices into pt, until it says true.
  template <class F>
  bool any_tetra(F&& fn) const {
    for (int f = 0; f < faces; ++f) {
      const int* v = face[f];
      if (size[f] == 3) {
        if (fn(0, v[0], v[1], v[2])) return true;
        continue;
      }
      for (int k = 0; k < 4; ++k)
        if (fn(0, centre[f], v[k], v[(k + 1) & 3])) return true;
    }
    return false;
  }
};

// Does one of the triangles `cand` meet one of cell c's tetrahedra? Most
// candidates of a cell near a surface lie beside it (a smooth surface is
// nearly flat across a cell), and most tetrahedra of a cell a triangle does
// cross lie beside the triangle: one orientation per point rules them out
// before the triangle/tetrahedron test (geometry/triangle_tetra.hpp).
bool meets_tetra(const Mesh& m, Index c, const Tris& tris, std::span<const std::int32_t> cand) {
  const CellFan fan(m, c);
  using Sides = std::array<std::int8_t, CellFan::kMaxPoints>;
  thread_local std::vector<std::int32_t> live;
  thread_local std::vector<Sides> side;
  live.clear();
  side.clear();
  for (const std::int32_t id : cand) {
    Sides s;
    if (fan.sides(tris.tree.triangle(id).data(), s.data())) continue;
    live.push_back(id);
    side.push_back(s);
  }
  if (live.empty()) return false;
  // Every pair the orientations settle first, CGAL's test for the pairs
  // left only if none meets: a triangle that plainly meets one tetrahedron
  // was often put to CGAL against its neighbours in the fan first. (On the
  // hybrid case's level-5 run: 40 % of pairs met plainly, 42 % missed
  // plainly, 18 % were left to CGAL before this ordering.)
  struct Pair {
    int tet[4];
    std::size_t k;
  };
  thread_local std::vector<Pair> unsure;
  unsure.clear();
  const bool met = fan.any_tetra([&](int a, int b, int c, int d) {
    const Point* const v[4] = {&fan.pt[a], &fan.pt[b], &fan.pt[c], &fan.pt[d]};
    const CGAL::Orientation tet = orientation(*v[0], *v[1], *v[2], *v[3]);
    if (tet == CGAL::COPLANAR) return false;  // degenerate: no volume
    for (std::size_t k = 0; k < live.size(); ++k) {
      const Sides& s = side[k];
      if (s[a] != 0 && s[a] == s[b] && s[a] == s[c] && s[a] == s[d]) continue;
      const std::int8_t sv[4] = {s[a], s[b], s[c], s[d]};
      const Contact ct = triangle_tetra_contact(tris[live[k]], v, tet, sv);
      if (ct == Contact::Meets) return true;
      if (ct == Contact::Unsure) unsure.push_back({{a, b, c, d}, k});
    }
    return false;
  });
  if (met) return true;
  for (const Pair& p : unsure)
    if (CGAL::do_intersect(tris[live[p.k]], Tetra(fan.pt[p.tet[0]], fan.pt[p.tet[1]], fan.pt[p.tet[2]], fan.pt[p.tet[3]])))
      return true;
  return false;
}

// The cell's box widened by a rounding margin: it covers a child corner
// computed by another cell, summing the same corners in another order (a few
// ulps).
CGAL::Bbox_3 widened(const double lo[3], const double hi[3]) {
  double margin = 0;
  for (int d = 0; d < 3; ++d) margin = std::max(margin, 1e-12 * (hi[d] - lo[d] + std::fabs(lo[d]) + std::fabs(hi[d])));
  return CGAL::Bbox_3(lo[0] - margin, lo[1] - margin, lo[2] - margin, hi[0] + margin, hi[1] + margin, hi[2] + margin);
}

// Appends the triangles that touch `box` (CGAL's exact triangle/box test),
// sorted: the tree's order depends on its layout; sorted, the lists (and the
// order the tests run in) depend on the triangles alone.
void from_tree(const DistanceTree& tree, const CGAL::Bbox_3& bbox,
               const CGAL::Bbox_3& box, std::vector<std::int32_t>& out) {
  if (!CGAL::do_overlap(box, bbox)) return;
  const std::size_t start = out.size();
  const double lo[3] = {box.xmin(), box.ymin(), box.zmin()}, hi[3] = {box.xmax(), box.ymax(), box.zmax()};
  tree.any_in_box(lo, hi, [&](std::int32_t id, const double* t) {
    if (CGAL::do_intersect(box, Tris::of(t))) out.push_back(id);
    return false;
  });
  std::sort(out.begin() + std::ptrdiff_t(start), out.end());
}

// Appends, in the tree's order, every triangle whose bounding box meets
// `box`: the candidates of the crossing counts, which any extra triangle
// leaves unchanged (one off a segment counts 0).
void box_candidates(const DistanceTree& tree, const CGAL::Bbox_3& bbox, const CGAL::Bbox_3& box,
                    std::vector<std::int32_t>& out) {
  if (!CGAL::do_overlap(box, bbox)) return;
  const double lo[3] = {box.xmin(), box.ymin(), box.zmin()}, hi[3] = {box.xmax(), box.ymax(), box.zmax()};
  tree.any_in_box(lo, hi, [&](std::int32_t id, const double*) {
    out.push_back(id);
    return false;
  });
}

}  // namespace

bool BodyIndex::crosses(const Mesh& m, Index c, Criterion crit) const {
  double lo[3], hi[3];
  cell_bbox(m, c, lo, hi);
  const CGAL::Bbox_3 box(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  // When the box decides, the walk stops at the first triangle that meets it.
  if (crit == Criterion::BBox || is_axis_aligned_box(m, c, lo, hi)) {
    if (!CGAL::do_overlap(box, impl_->bbox)) return false;
    return impl_->tree.any_in_box(lo, hi,
                                  [&](std::int32_t, const double* t) { return CGAL::do_intersect(box, Tris::of(t)); });
  }
  // Candidates: triangles that touch the cell's box (exact triangle/box test),
  // from one walk of the tree.
  thread_local std::vector<std::int32_t> cand;
  cand.clear();
  from_tree(impl_->tree, impl_->bbox, box, cand);
  if (cand.empty()) return false;
  return meets_tetra(m, c, impl_->tris, cand);
}

constexpr int kListedStride = 15;

void BodyIndex::Listed::load(std::span<const std::int32_t> list) {
  list_.assign(list.begin(), list.end());
  boxes_.resize(list.size() * kListedStride);
  for (std::size_t k = 0; k < list.size(); ++k) {
    double* b = boxes_.data() + k * kListedStride;
    const std::array<double, 9> t = index_.impl_->tree.triangle(list[k]);
    std::copy(t.begin(), t.end(), b + 6);
    for (int d = 0; d < 3; ++d) {
      b[d] = std::min({b[6 + d], b[9 + d], b[12 + d]});
      b[3 + d] = std::max({b[6 + d], b[9 + d], b[12 + d]});
    }
  }
}

bool BodyIndex::Listed::crosses(const Mesh& m, Index c) {
  double lo[3], hi[3];
  cell_bbox(m, c, lo, hi);
  const CGAL::Bbox_3 box(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  const bool aligned = is_axis_aligned_box(m, c, lo, hi);
  cand_.clear();
  for (std::size_t k = 0; k < list_.size(); ++k) {
    const double* b = boxes_.data() + k * kListedStride;
    // A triangle whose box misses the cell's misses the cell.
    if (b[0] > hi[0] || b[3] < lo[0] || b[1] > hi[1] || b[4] < lo[1] || b[2] > hi[2] || b[5] < lo[2]) continue;
    if (!CGAL::do_intersect(box, Tris::of(b + 6))) continue;
    if (aligned) return true;  // the box is the cell
    cand_.push_back(list_[k]);
  }
  return !cand_.empty() && meets_tetra(m, c, index_.impl_->tris, cand_);
}

void BodyIndex::winding_changes(const double a[3], const double* const* x, int count,
                                std::span<const std::int32_t> among, int* change, bool* ok) const {
  // The segments' directions x - a, made once for every triangle's edges.
  constexpr int kBlock = 16;
  for (; count > kBlock; count -= kBlock, x += kBlock, change += kBlock, ok += kBlock)
    winding_changes(a, x, kBlock, among, change, ok);
  double dir[kBlock][3];
  bool dir_tiny[kBlock];
  for (int k = 0; k < count; ++k) {
    change[k] = 0;
    ok[k] = true;
    for (int d = 0; d < 3; ++d) dir[k][d] = x[k][d] - a[d];
    dir_tiny[k] = has_tiny(dir[k]);
  }
  const Point pa(a[0], a[1], a[2]);
  for (const std::int32_t id : among) {
    const std::array<double, 9> corners = impl_->tree.triangle(id);
    const double* t = corners.data();
    const PlaneSide plane(t);
    const CGAL::Orientation sa = plane(a);
    std::optional<EdgeMinors> edges;  // made for the first segment through the plane
    for (int k = 0; k < count; ++k) {
      if (!ok[k]) continue;
      const CGAL::Orientation sb = plane(x[k]);
      if (sa == sb && sa != CGAL::COPLANAR) continue;  // both ends on one side
      const Point pb(x[k][0], x[k][1], x[k][2]);
      // An end on the plane, or the segment in it: only a miss of the
      // whole triangle leaves the count alone; otherwise it is not trusted.
      if (sa == CGAL::COPLANAR || sb == CGAL::COPLANAR) {
        if (CGAL::do_intersect(K::Segment_3(pa, pb), impl_->tris[id])) ok[k] = false;
        continue;
      }
      // The segment crosses the plane: through the triangle when the three
      // edges see it turn the same way; on an edge or corner when one is 0.
      // Two edges turning opposite ways settle a miss.
      if (!edges) edges.emplace(a, t);
      auto edge = [&](int e) {
        CGAL::Orientation o;
        if (!(edges->tiny | dir_tiny[k]) && edges->sign(e, dir[k], o)) return o;
        const int f = (e + 1) % 3;
        return CGAL::orientation(pa, pb, Point(t[3 * e], t[3 * e + 1], t[3 * e + 2]),
                                 Point(t[3 * f], t[3 * f + 1], t[3 * f + 2]));
      };
      const CGAL::Orientation e0 = edge(0), e1 = edge(1);
      if (e0 * e1 < 0) continue;  // misses
      const CGAL::Orientation e2 = edge(2);
      if (e0 * e2 < 0 || e1 * e2 < 0) continue;  // misses
      if (e0 == CGAL::COPLANAR || e1 == CGAL::COPLANAR || e2 == CGAL::COPLANAR) {
        ok[k] = false;  // an edge or corner
        continue;
      }
      change[k] += sa == CGAL::POSITIVE ? 1 : -1;  // from the side the triangle faces: into the body
    }
  }
}

bool BodyIndex::on_surface(const double p[3], std::span<const std::int32_t> among) const {
  const Point q(p[0], p[1], p[2]);
  for (const std::int32_t id : among)
    if (CGAL::do_intersect(impl_->tris[id], q)) return true;
  return false;
}

bool BodyIndex::winding_from_outside(const double p[3], int& w) const {
  if (impl_->tris.empty()) {  // no surface: outside everywhere
    w = 0;
    return true;
  }
  const CGAL::Bbox_3& bb = impl_->bbox;
  const double lo[3] = {bb.xmin(), bb.ymin(), bb.zmin()}, hi[3] = {bb.xmax(), bb.ymax(), bb.zmax()};
  // The six directions by the length of their way out (shorter: fewer
  // triangles to list); each ends a box-width beyond the box.
  struct Way {
    double length;
    int axis, sign;
  };
  Way ways[6];
  for (int d = 0; d < 3; ++d) {
    ways[2 * d] = {std::max(0.0, hi[d] - p[d]), d, 1};
    ways[2 * d + 1] = {std::max(0.0, p[d] - lo[d]), d, -1};
  }
  std::sort(std::begin(ways), std::end(ways), [](const Way& a, const Way& b) {
    return a.length < b.length || (a.length == b.length && 2 * a.axis + (a.sign < 0) < 2 * b.axis + (b.sign < 0));
  });
  thread_local std::vector<std::int32_t> among;
  for (const Way& way : ways) {
    const int d = way.axis;
    const double width = hi[d] - lo[d] + 1.0;
    double out[3] = {p[0], p[1], p[2]};
    out[d] = way.sign > 0 ? std::max(p[d], hi[d]) + width : std::min(p[d], lo[d]) - width;
    // The segment is its own box: every triangle it meets meets the box.
    const CGAL::Bbox_3 box(std::min(p[0], out[0]), std::min(p[1], out[1]), std::min(p[2], out[2]),
                           std::max(p[0], out[0]), std::max(p[1], out[1]), std::max(p[2], out[2]));
    among.clear();
    box_candidates(impl_->tree, impl_->bbox, box, among);
    const double* to[1] = {p};
    int change = 0;
    bool ok = false;
    winding_changes(out, to, 1, among, &change, &ok);
    if (ok) {
      w = change;  // 0 outside the box, plus the change from there to p
      return true;
    }
  }
  return false;
}

void BodyIndex::touching(const Mesh& m, Index c, std::vector<std::int32_t>& out) const {
  double lo[3], hi[3];
  cell_bbox(m, c, lo, hi);
  from_tree(impl_->tree, impl_->bbox, widened(lo, hi), out);
}

void BodyIndex::near_box(const Mesh& m, Index c, std::vector<std::int32_t>& out) const {
  double lo[3], hi[3];
  cell_bbox(m, c, lo, hi);
  near_box(lo, hi, out);
}

void BodyIndex::near_box(const double lo[3], const double hi[3], std::vector<std::int32_t>& out) const {
  box_candidates(impl_->tree, impl_->bbox, widened(lo, hi), out);
}

bool BodyIndex::may_reach(const double lo[3], const double hi[3], double reach) const {
  if (impl_->tris.size() == 0) return false;
  const CGAL::Bbox_3& b = impl_->bbox;
  double gap2 = 0;
  for (int d = 0; d < 3; ++d) {
    const double g = std::max({b.min(d) - hi[d], lo[d] - b.max(d), 0.0});
    gap2 += g * g;
  }
  return gap2 <= reach * reach;
}

bool BodyIndex::crosses(const Mesh& m, Index c, Criterion crit, const std::span<const std::int32_t>* among,
                        std::vector<std::int32_t>& touching) const {
  double lo[3], hi[3];
  cell_bbox(m, c, lo, hi);
  const CGAL::Bbox_3 box(lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  const CGAL::Bbox_3 wide = widened(lo, hi);
  const std::size_t start = touching.size();
  const Tris& tri = impl_->tris;
  if (among) {
    for (const std::int32_t t : *among)
      if (CGAL::do_intersect(wide, tri[t])) touching.push_back(t);
  } else {
    from_tree(impl_->tree, impl_->bbox, wide, touching);
  }
  // The crossing itself, on the exact box, as crosses() above decides it.
  thread_local std::vector<std::int32_t> cand;
  cand.clear();
  for (std::size_t k = start; k < touching.size(); ++k)
    if (CGAL::do_intersect(box, tri[touching[k]])) cand.push_back(touching[k]);
  if (cand.empty()) return false;
  if (crit == Criterion::BBox || is_axis_aligned_box(m, c, lo, hi)) return true;
  return meets_tetra(m, c, impl_->tris, cand);
}

}  // namespace immerse
