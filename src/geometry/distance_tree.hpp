// Nearest point of a triangle surface, for the many point queries of the
// distance field and the distance bands, and the box walks of the crossing
// tests: a bounding-box hierarchy in flat arrays (quads of four places,
// two levels of a median tree a step; triangles kept in leaf order by
// shared vertices), walked nearer place first inside a bound that shrinks as
// triangles are found.
//
// Why not CGAL's AABB tree: its closest-point query starts every walk from
// a k-d tree of sample points and carries CGAL's generic traversal; near a
// 1-million-triangle wall it took 12 us per point (bench/micro,
// BM_distance). A query bounded by a cutoff, as the mask's distance and the
// bands ask, can stop at the root. Its box walks listed the same triangles
// as this tree's, slower, and one tree is built instead of two. Distances
// are values, not predicates, and each crossing is still decided by CGAL's
// exact test: no exactness is lost by leaving CGAL's tree.
#pragma once
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <vector>
#include <xmmintrin.h>

#include "core/default_init.hpp"
#include "geometry/surface.hpp"

namespace immerse {

// The float at or below, at or above a double: the places' boxes are kept in
// floats and must still enclose what they bound, and a query box rounded
// outwards meets every box its doubles meet.
inline float float_below(double x) {
  const float f = float(x);
  return double(f) > x ? std::nextafter(f, -INFINITY) : f;
}
inline float float_above(double x) {
  const float f = float(x);
  return double(f) < x ? std::nextafter(f, INFINITY) : f;
}

class DistanceTree {
public:
  explicit DistanceTree(const Surface& s);

  struct Nearest {
    double d2 = INFINITY;    // squared distance; the bound when nothing is nearer
    std::int32_t tri = -1;   // the surface's triangle, -1 when nothing is nearer than the bound
    bool interior = false;   // the nearest point lies inside the triangle (not on an edge or corner)
    double normal_side = 0;  // (p - nearest) . (triangle's area vector), for a face-interior nearest point
  };
  // The nearest triangle at squared distance below `bound2`. Thread-safe;
  // the walk depends on p alone, so the answer does not depend on threads.
  // (Starting the walk from the last point's nearest triangle, along runs of
  // mesh points, measured no faster: the walk's cost is the leaves whose
  // boxes the nearest distance reaches, not finding the first one.)
  Nearest nearest(const double p[3], double bound2 = INFINITY) const;

  // Calls f(id, corners) for every triangle whose bounding box meets the
  // box [lo, hi] (closed), with its id and its 9 coordinates (from the
  // tree's vertices, already in cache: no lookup of the id's place; valid
  // during the call), until f returns
  // true; returns whether one did: the
  // walks of every crossing test (BodyIndex), each triangle then decided by
  // CGAL's exact test. The order of the calls is the tree's. The walk
  // steps down the quads, as nearest() does: on the mask's cut test near
  // the 1-million-triangle body 0.041-0.042 s against 0.047-0.050 s node
  // by node (alternated, four runs each), 0.036-0.037 against 0.043-0.046 s
  // on the re-mesh.
  template <class F>
  bool any_in_box(const double lo[3], const double hi[3], F&& f) const {
    if (id_.empty() || !meets(root_lo_, root_hi_, lo, hi)) return false;
    // A leaf's triangles, each by its own box in doubles: the places' float
    // boxes below only decide which leaves are reached.
    auto leaf = [&](std::int32_t first, std::int32_t count) {
      for (std::int32_t k = first; k < first + count; ++k) {
        double t[9];
        corners(k, t);
        double tlo[3], thi[3];
        for (int d = 0; d < 3; ++d) {
          tlo[d] = std::min({t[d], t[3 + d], t[6 + d]});
          thi[d] = std::max({t[d], t[3 + d], t[6 + d]});
        }
        if (meets(tlo, thi, lo, hi) && f(id_[k], t)) return true;
      }
      return false;
    };
    if (quads_.empty()) return leaf(0, std::int32_t(id_.size()));  // the root is a leaf
    // Down the quads, two levels a step, four places tested at once
    // against the box rounded outwards to floats (a place it meets in
    // doubles it meets in floats; an unused place's empty box meets none).
    __m128 qlo[3], qhi[3];
    for (int d = 0; d < 3; ++d) {
      qlo[d] = _mm_set1_ps(float_below(lo[d]));
      qhi[d] = _mm_set1_ps(float_above(hi[d]));
    }
    std::int32_t stack[kStack];
    int top = 0;
    stack[top++] = 0;
    while (top > 0) {
      const Quad& q = quads_[stack[--top]];
      __m128 in = _mm_and_ps(_mm_cmple_ps(_mm_load_ps(q.lo[0]), qhi[0]), _mm_cmple_ps(qlo[0], _mm_load_ps(q.hi[0])));
      for (int d = 1; d < 3; ++d)
        in = _mm_and_ps(in, _mm_and_ps(_mm_cmple_ps(_mm_load_ps(q.lo[d]), qhi[d]), _mm_cmple_ps(qlo[d], _mm_load_ps(q.hi[d]))));
      for (unsigned mask = unsigned(_mm_movemask_ps(in)); mask != 0; mask &= mask - 1) {
        const int k = __builtin_ctz(mask);
        if (q.ref[k] < 0) continue;  // unused: met only by a box of all space
        if (q.count[k] == 0)
          stack[top++] = q.ref[k];
        else if (leaf(q.ref[k], q.count[k]))
          return true;
      }
    }
    return false;
  }

  std::size_t triangles() const { return id_.size(); }
  // The 9 coordinates of the surface's triangle `id` (from the tree's
  // vertices: the crossing tests read them instead of keeping a copy).
  std::array<double, 9> triangle(std::int32_t id) const {
    std::array<double, 9> t;
    corners(slot_[id], t.data());
    return t;
  }
  // A bound on the rounding of a computed distance d: its error grows with
  // the triangle (the offsets p - corner it is made of) and with d, not with
  // the coordinates, and stays far below 1e-12 (longest edge + d).
  double rounding(double d) const { return 1e-12 * (longest_edge_ + d); }

private:
  friend struct DistanceTreeProbe;  // tests/test_distance_tree.cpp: the bounds, place by place
  // A walk holds at most three entries per two levels (it pops one, pushes
  // four) plus four: median splits of fewer than 2^31 triangles are under 32
  // levels deep.
  static constexpr int kStack = 64;
  template <class A, class B>
  static bool meets(const A* alo, const A* ahi, const B* blo, const B* bhi) {
    return alo[0] <= bhi[0] && blo[0] <= ahi[0] && alo[1] <= bhi[1] && blo[1] <= ahi[1] && alo[2] <= bhi[2] &&
           blo[2] <= ahi[2];
  }
  // The nearest-triangle walk steps two levels at a time: a quad holds
  // what the walk needs of the (up to) four grandchildren of an inner node
  // (a child that is a leaf stands in for its own), side by side, so that
  // four boxes are tested together and no node is read: the boxes, and the
  // flat-patch bounds and leaves' triangles read when a place is reached.
  // (The walks read each place's node, a line of its own, when they reached
  // it: 16 % of perf's samples of a distance walk near the
  // 1-million-triangle wall fell on that load. Without it, bench/micro
  // BM_distance at the wall 2.65-2.86 against 2.86-3.11 us, five runs each;
  // that body's mask: labels 19.2-21.7 against 18.4-19.6 M points/s,
  // distances 0.357-0.370 against 0.365-0.392 s. The nodes are dropped
  // after the build: 5-8 MiB off the re-mesh's and that mask's peaks.)
  // Unused places have an empty box (lo > hi), which no point comes near.
  struct alignas(64) Quad {
    // The two lines read when the quad's places are pushed:
    float lo[3][4], hi[3][4];  // boxes, rounded outwards
    std::int32_t ref[4];  // an inner place's quad; a leaf's first triangle (leaf order); -1 unused
    std::uint8_t count[4];  // a leaf's triangles, 0 for an inner or unused place
    // and the two read when a place is reached. A second bound, for a
    // nearly flat patch (most places near the leaves of a smooth surface):
    // the slab |n.(x - c)| <= t about the mean normal n, and the cylinder of
    // radius r about the axis through c along n. A box leans across a patch
    // that is oblique to the axes and reaches beyond it; this bound does
    // not, and leaves a walk the leaves over the point's foot where the box
    // leaves a disc of them. t is infinite at a place without it: unused, over
    // more than 256 triangles, or where it is not worth its cost (the slab
    // not thinner than the radius).
    alignas(64) float c[3][4];
    float n[3][4], t[4], r[4];
  };
  // A lower bound on the squared distance from p to the triangles of a
  // quad's place k with a flat-patch bound (its box gives another).
  static double flat_d2(const Quad& q, int k, const double p[3]);
  FillLater<Quad> quads_;  // quads_[0]: the root's
  // Lower bounds on the squared distances from p to a quad's four boxes,
  // computed in floats (four at a time) and lowered past their rounding.
  static void quad_d2(const Quad& q, const double p[3], double out[4]);
  float root_lo_[3] = {0, 0, 0}, root_hi_[3] = {0, 0, 0};  // the root's box, rounded outwards
  // The triangles in leaf order, by their corners: 3 vertex numbers each
  // into xyz_ (3 coordinates a vertex, exactly the surface's). A vertex is
  // shared by the triangles that meet at it as far as a small cache of the
  // last vertices made finds it, in leaf order (mostly: 0.55 vertices a
  // triangle on the suite's cylinder, where every vertex has 6): 25 bytes a
  // triangle against the 72 of a copy of each.
  FillLater<std::int32_t> corner_;
  FillLater<double> xyz_;
  void corners(std::int32_t k, double t[9]) const {
    const std::int32_t* v = &corner_[3 * std::size_t(k)];
    for (int j = 0; j < 3; ++j) {
      const double* x = &xyz_[3 * std::size_t(v[j])];
      t[3 * j] = x[0];
      t[3 * j + 1] = x[1];
      t[3 * j + 2] = x[2];
    }
  }
  // corner_ and xyz_ from the n triangles in leaf order (tri(k): the 9
  // coordinates of the k-th).
  template <class Tri>
  void weld(std::size_t n, const Tri& tri);
  std::vector<std::int32_t> id_;  // the surface's index of each
  std::vector<std::int32_t> slot_;  // and back: each surface triangle's place in leaf order
  double longest_edge_ = 0;
};

}  // namespace immerse
