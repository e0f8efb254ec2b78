// The distance tree (geometry/distance_tree) against CGAL's point-triangle
// distance over every triangle, an independent implementation: nearest
// distance and triangle, the bound, and the face-interior flag.
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "geometry/body_index.hpp"
#include "geometry/distance_tree.hpp"
#include "support/fixtures.hpp"

using namespace immerse;

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;

double cgal_d2(const Surface& s, std::size_t t, const double p[3]) {
  const double* a = s.tri.data() + 9 * t;
  const K::Triangle_3 tri(K::Point_3(a[0], a[1], a[2]), K::Point_3(a[3], a[4], a[5]), K::Point_3(a[6], a[7], a[8]));
  return CGAL::to_double(CGAL::squared_distance(K::Point_3(p[0], p[1], p[2]), tri));
}

double brute_d2(const Surface& s, const double p[3]) {
  double best = INFINITY;
  for (std::size_t t = 0; t < s.size(); ++t) best = std::min(best, cgal_d2(s, t, p));
  return best;
}

// A sphere and a soup of random triangles (slivers among them) around it:
// corners, edges and faces all come nearest somewhere.
Surface test_surface(std::mt19937& rng) {
  Surface s = test::sphere_surface(0.5, 0.5, 0.5, 0.3, 3);
  std::uniform_real_distribution<double> u(-0.2, 1.2), small(-0.05, 0.05);
  for (int t = 0; t < 300; ++t) {
    double a[3];
    for (double& x : a) x = u(rng);
    for (int v = 0; v < 3; ++v)
      for (int d = 0; d < 3; ++d) s.tri.push_back(a[d] + (v == 0 ? 0.0 : small(rng) * (t % 5 == 0 && d > 0 ? 0.01 : 1)));
  }
  return s;
}

double tolerance(double d2) { return 1e-12 * (d2 + 1e-6); }

}  // namespace

TEST(DistanceTree, NearestMatchesEveryTriangleChecked) {
  std::mt19937 rng(7);
  const Surface s = test_surface(rng);
  const DistanceTree tree(s);
  ASSERT_EQ(tree.triangles(), s.size());
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  int interior = 0;
  for (int k = 0; k < 2000; ++k) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    const double want = brute_d2(s, p);
    const DistanceTree::Nearest n = tree.nearest(p);
    ASSERT_GE(n.tri, 0);
    EXPECT_NEAR(n.d2, want, tolerance(want)) << k;
    // The triangle it names is at that distance.
    EXPECT_NEAR(cgal_d2(s, std::size_t(n.tri), p), want, tolerance(want)) << k;
    if (n.interior) {
      ++interior;
      // Inside the face the offset is along the normal: |side| / |n| = d.
      const double* a = s.tri.data() + 9 * std::size_t(n.tri);
      const double e1[3] = {a[3] - a[0], a[4] - a[1], a[5] - a[2]}, e2[3] = {a[6] - a[0], a[7] - a[1], a[8] - a[2]};
      const double nrm[3] = {e1[1] * e2[2] - e1[2] * e2[1], e1[2] * e2[0] - e1[0] * e2[2], e1[0] * e2[1] - e1[1] * e2[0]};
      const double nn = nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2];
      const double side = (p[0] - a[0]) * nrm[0] + (p[1] - a[1]) * nrm[1] + (p[2] - a[2]) * nrm[2];
      EXPECT_NEAR(n.normal_side, side, 1e-12 * std::sqrt(nn)) << k;
      EXPECT_NEAR(n.normal_side * n.normal_side / nn, want, tolerance(want)) << k;
    }
  }
  EXPECT_GT(interior, 20);    // faces are nearest to some points
  EXPECT_LT(interior, 1000);  // corners and edges to most: the soup's small triangles
}

// Small trees, whose walks start at a root that is a leaf (up to 8
// triangles: no quads) or at a root quad with leaves among its places (9 to
// 16): the same answers as every triangle checked, with and without a bound.
TEST(DistanceTree, SmallTreesFindTheNearest) {
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  for (const std::size_t keep : {std::size_t(1), std::size_t(5), std::size_t(8), std::size_t(9), std::size_t(12),
                                 std::size_t(16), std::size_t(17)}) {
    Surface s = test_surface(rng);
    s.tri.resize(9 * keep);
    const DistanceTree tree(s);
    for (int k = 0; k < 300; ++k) {
      const double p[3] = {u(rng), u(rng), u(rng)};
      const double want = brute_d2(s, p);
      const DistanceTree::Nearest n = tree.nearest(p);
      ASSERT_GE(n.tri, 0) << keep << " triangles, point " << k;
      EXPECT_NEAR(n.d2, want, tolerance(want)) << keep << " triangles, point " << k;
      EXPECT_NEAR(cgal_d2(s, std::size_t(n.tri), p), want, tolerance(want)) << keep << " triangles, point " << k;
      EXPECT_LT(tree.nearest(p, want * (1 - 1e-9)).tri, 0) << keep << " triangles, point " << k;
    }
  }
}

TEST(DistanceTree, TheBoundCutsOffNothingNearer) {
  std::mt19937 rng(11);
  const Surface s = test_surface(rng);
  const DistanceTree tree(s);
  std::uniform_real_distribution<double> u(-0.5, 1.5);
  for (int k = 0; k < 1000; ++k) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    const double want = brute_d2(s, p);
    // Nothing nearer than a bound below the distance; the nearest under one above.
    EXPECT_LT(tree.nearest(p, want * (1 - 1e-9)).tri, 0) << k;
    const DistanceTree::Nearest above = tree.nearest(p, want * (1 + 1e-9) + 1e-300);
    ASSERT_GE(above.tri, 0) << k;
    EXPECT_NEAR(above.d2, want, tolerance(want));
  }
}

// The box walk lists exactly the triangles whose boxes meet the query box,
// closed (a box that only touches one counts, one an ulp short does not),
// whatever the tree's shape: a root that is a leaf, a few levels, many.
// Each list is checked against every triangle's box, and a walk told to
// stop at the first stops there.
TEST(DistanceTree, TheBoxWalkListsEveryTriangleWhoseBoxMeets) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-0.3, 1.3), size(0.0, 0.4);
  for (const std::size_t keep : {std::size_t(5), std::size_t(8), std::size_t(9), std::size_t(37), std::size_t(0)}) {
    Surface s = test_surface(rng);
    if (keep > 0) s.tri.resize(9 * keep);
    const DistanceTree tree(s);
    auto box_of = [&](std::size_t t, double lo[3], double hi[3]) {
      const double* a = s.tri.data() + 9 * t;
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min({a[d], a[3 + d], a[6 + d]});
        hi[d] = std::max({a[d], a[3 + d], a[6 + d]});
      }
    };
    for (int k = 0; k < 600; ++k) {
      double lo[3], hi[3];
      const std::size_t t = std::size_t(k) % s.size();
      if (k % 4 == 0) {  // random
        for (int d = 0; d < 3; ++d) {
          lo[d] = u(rng);
          hi[d] = lo[d] + size(rng) * (k % 8 == 0 ? 0.05 : 1);
        }
      } else if (k % 4 == 1) {  // a triangle's own box
        box_of(t, lo, hi);
      } else {  // beside a triangle's box along one axis: touching it, or an ulp short
        box_of(t, lo, hi);
        const int d = k % 3;
        hi[d] = k % 4 == 2 ? lo[d] : std::nextafter(lo[d], -INFINITY);
        lo[d] -= 0.01;
      }
      std::vector<std::int32_t> want, got;
      for (std::size_t i = 0; i < s.size(); ++i) {
        double a[3], b[3];
        box_of(i, a, b);
        bool meets = true;
        for (int d = 0; d < 3; ++d) meets = meets && a[d] <= hi[d] && lo[d] <= b[d];
        if (meets) want.push_back(std::int32_t(i));
      }
      EXPECT_FALSE(tree.any_in_box(lo, hi, [&](std::int32_t id, const double*) {
        got.push_back(id);
        return false;
      }));
      std::sort(got.begin(), got.end());
      ASSERT_EQ(got, want) << "surface of " << s.size() << ", box " << k;
      int calls = 0;
      EXPECT_EQ(tree.any_in_box(lo, hi, [&](std::int32_t, const double*) { return ++calls > 0; }), !want.empty());
      EXPECT_EQ(calls, want.empty() ? 0 : 1);
    }
    // Boxes beyond the floats: all of space (the only box that meets the
    // quads' unused places, whose ref is -1), one past FLT_MAX either
    // way around the surface, and one wholly beyond it.
    auto listed = [&](const double lo[3], const double hi[3]) {
      std::vector<std::int32_t> got;
      tree.any_in_box(lo, hi, [&](std::int32_t id, const double*) {
        got.push_back(id);
        return false;
      });
      return got.size();
    };
    const double all_lo[3] = {-INFINITY, -INFINITY, -INFINITY}, all_hi[3] = {INFINITY, INFINITY, INFINITY};
    const double big_lo[3] = {-1e300, -1e300, -1e300}, big_hi[3] = {1e300, 1e300, 1e300};
    const double far_lo[3] = {1e39, -1, -1}, far_hi[3] = {1e300, 2, 2};
    EXPECT_EQ(listed(all_lo, all_hi), s.size());
    EXPECT_EQ(listed(big_lo, big_hi), s.size());
    EXPECT_EQ(listed(far_lo, far_hi), 0u);
  }
}

// Places over nearly flat patches are also bounded by their slab and radius
// about the mean normal (DistanceTree::flat_d2). On a finely triangulated
// plane, oblique to the axes (its boxes lean past it) and away from the
// origin, and on a gently curved strip beside it, that bound must cut off
// no nearer triangle: above vertices and edges, on the plane, beside its rim.
namespace {

// A finely triangulated sheet, oblique to the axes (its boxes lean past it),
// at offset o: a plane over a in [0, 1], curving away over a in [1, 2].
struct Sheet {
  double o[3], u[3] = {0.6, 0.8, 0}, v[3] = {-0.48, 0.36, 0.8}, w[3];  // w = u x v, the normal
  static constexpr int n = 40;
  static constexpr double h = 1.0 / n;
  Surface s;
  Sheet(double ox, double oy, double oz) : o{ox, oy, oz} {
    w[0] = u[1] * v[2] - u[2] * v[1], w[1] = u[2] * v[0] - u[0] * v[2], w[2] = u[0] * v[1] - u[1] * v[0];
    for (int i = 0; i < 2 * n; ++i)
      for (int j = 0; j < n; ++j) {
        const double bend = i >= n ? 0.05 : 0.0;
        double p00[3], p10[3], p01[3], p11[3];
        at(i * h, j * h, bend, p00), at((i + 1) * h, j * h, bend, p10), at(i * h, (j + 1) * h, bend, p01),
            at((i + 1) * h, (j + 1) * h, bend, p11);
        for (const double* t : {p00, p10, p11, p00, p11, p01}) s.tri.insert(s.tri.end(), t, t + 3);
      }
  }
  void at(double a, double b, double bend, double* x) const {
    for (int d = 0; d < 3; ++d) x[d] = o[d] + a * u[d] + b * v[d] + bend * (a - 1) * (a - 1) * w[d];
  }
  // Points by kind k % 3: on grid lines (above vertices and edges) lifted
  // off the plane, on the plane itself, anywhere lifted by up to `lift`.
  void point(std::mt19937& rng, int k, double lift, double* p) const {
    std::uniform_real_distribution<double> along(-0.1, 2.1), across(-0.1, 1.1), off(-lift, lift);
    const double a = k % 3 == 0 ? std::round(along(rng) * n) * h : along(rng);
    const double b = k % 3 == 0 ? std::round(across(rng) * n) * h : across(rng);
    at(a, b, 0.0, p);
    const double l = k % 3 == 1 ? 0.0 : off(rng);
    for (int d = 0; d < 3; ++d) p[d] += l * w[d];
  }
};

}  // namespace

namespace immerse {
// The tree's insides, for the place-by-place checks below.
struct DistanceTreeProbe {
  // The triangles under place k of quad q, [first, last) in leaf order.
  static std::pair<std::int32_t, std::int32_t> range(const DistanceTree& t, const DistanceTree::Quad& q, int k) {
    if (q.count[k] > 0) return {q.ref[k], q.ref[k] + q.count[k]};
    const DistanceTree::Quad& below = t.quads_[q.ref[k]];
    std::pair<std::int32_t, std::int32_t> r{INT32_MAX, INT32_MIN};
    for (int j = 0; j < 4; ++j)
      if (below.ref[j] >= 0) {
        const auto [first, last] = range(t, below, j);
        r = {std::min(r.first, first), std::max(r.second, last)};
      }
    return r;
  }
  // The places' ranges, independently of range(): the root quad's used
  // places tile [0, n) in order, and each inner place's quad's tile the
  // place's own (pre-order keeps a subtree's triangles together). Returns
  // the number of places.
  static std::size_t tile(const DistanceTree& t) {
    std::size_t places = 0;
    auto rec = [&](auto&& self, std::int32_t qi, std::int32_t first, std::int32_t last) -> void {
      const DistanceTree::Quad& q = t.quads_[std::size_t(qi)];
      std::int32_t at = first;
      for (int k = 0; k < 4; ++k) {
        if (q.ref[k] < 0) continue;
        ++places;
        const auto [f, l] = range(t, q, k);
        EXPECT_EQ(f, at) << "quad " << qi << " place " << k;
        EXPECT_GT(l, f) << "quad " << qi << " place " << k;
        if (q.count[k] == 0) self(self, q.ref[k], f, l);
        at = l;
      }
      EXPECT_EQ(at, last) << "quad " << qi;
    };
    if (!t.quads_.empty()) rec(rec, 0, 0, std::int32_t(t.id_.size()));
    return places;
  }
  static double exact_d2(const DistanceTree& t, const Surface& s, const DistanceTree::Quad& q, int k,
                         const double p[3]) {
    const auto [first, last] = range(t, q, k);
    double exact = INFINITY;
    for (std::int32_t i = first; i < last; ++i) exact = std::min(exact, cgal_d2(s, std::size_t(t.id_[i]), p));
    return exact;
  }
  // Over every place with the flat-patch bound: the bound at p must not
  // exceed the distance to any of its triangles (CGAL's). Returns the
  // number of such places.
  static int check(const DistanceTree& t, const Surface& s, const double p[3]) {
    int flat = 0;
    for (const DistanceTree::Quad& q : t.quads_)
      for (int k = 0; k < 4; ++k) {
        if (q.ref[k] < 0 || !(q.t[k] < INFINITY)) continue;
        ++flat;
        EXPECT_LE(DistanceTree::flat_d2(q, k, p), exact_d2(t, s, q, k, p)) << "place " << k;
      }
    return flat;
  }
  static std::size_t vertices(const DistanceTree& t) { return t.xyz_.size() / 3; }
  // Over every quad of the walk: each place's float bound at p must not
  // exceed the distance to any triangle under it (CGAL's). Returns the
  // number of places checked.
  static int check_quads(const DistanceTree& t, const Surface& s, const double p[3]) {
    int places = 0;
    for (const DistanceTree::Quad& q : t.quads_) {
      double bound[4];
      DistanceTree::quad_d2(q, p, bound);
      for (int k = 0; k < 4; ++k) {
        if (q.ref[k] < 0) {
          EXPECT_EQ(bound[k], INFINITY);  // an unused place is never walked
          continue;
        }
        ++places;
        EXPECT_LE(bound[k], exact_d2(t, s, q, k, p)) << "place " << k;
      }
    }
    return places;
  }
};
}  // namespace immerse

// Places over nearly flat patches are also bounded by their slab and radius
// about the mean normal (DistanceTree::flat_d2). That bound must cut off no
// nearer triangle: above vertices and edges, on the plane, beside its rim.
TEST(DistanceTree, TheFlatPatchBoundCutsOffNothingNearer) {
  const Sheet sheet(3, -7, 5);
  const DistanceTree tree(sheet.s);
  std::mt19937 rng(5);
  for (int k = 0; k < 3000; ++k) {
    double p[3];
    sheet.point(rng, k, 0.05, p);
    const double want = brute_d2(sheet.s, p);
    const DistanceTree::Nearest got = tree.nearest(p);
    ASSERT_GE(got.tri, 0) << k;
    EXPECT_NEAR(got.d2, want, tolerance(want)) << k;
    EXPECT_LT(tree.nearest(p, want * (1 - 1e-9)).tri, 0) << k;
  }
}

namespace {
// Runs check(tree, sheet, p) at `count` points of a sheet at the origin and
// of one 2000 away (where floats are coarse next to the triangles), the
// first half 1e-13 off the sheet, the rest up to 0.05 off; returns the sums
// of what check returns, per sheet.
template <class Check>
std::array<int, 2> over_sheets(unsigned seed, int count, Check&& check) {
  std::array<int, 2> sum{0, 0};
  for (int i = 0; i < 2; ++i) {
    const double far = i == 0 ? 0.0 : 2000.0;
    const Sheet sheet(3 + far, -7 - far, 5 + 0.5 * far);
    const DistanceTree tree(sheet.s);
    std::mt19937 rng(seed);
    for (int k = 0; k < count; ++k) {
      double p[3];
      sheet.point(rng, k, k < count / 2 ? 1e-13 : 0.05, p);
      sum[i] += check(tree, sheet.s, p);
    }
  }
  return sum;
}
}  // namespace

// The bound itself, place by place, against every triangle under the place.
TEST(DistanceTree, TheFlatPatchBoundIsBelowEveryTriangle) {
  const auto flat = over_sheets(8, 60, DistanceTreeProbe::check);
  for (const int f : flat) EXPECT_GT(f, 60 * 100);  // most places near the leaves carry it
}

// The walk's four-box bounds (floats), place by place, against every
// triangle under the place: on grid lines the triangles' boxes end, and at
// 2000 from the origin a float's step (2.4e-4) is far coarser than the
// distances.
TEST(DistanceTree, TheQuadBoundsAreBelowEveryTriangle) {
  const auto places = over_sheets(9, 40, DistanceTreeProbe::check_quads);
  for (const int n : places) EXPECT_GT(n, 40 * 1000);
}

// The quads' places, walked from the root, cover every triangle once, in
// leaf order: what the walks and the checks above take a place to hold.
TEST(DistanceTree, ThePlacesTileTheLeafOrder) {
  std::mt19937 rng(17);
  for (const std::size_t keep : {std::size_t(9), std::size_t(16), std::size_t(37), std::size_t(0)}) {
    Surface s = test_surface(rng);
    if (keep > 0) s.tri.resize(9 * keep);
    const DistanceTree tree(s);
    EXPECT_GE(DistanceTreeProbe::tile(tree), std::size_t(2)) << s.size() << " triangles";
  }
  const Sheet sheet(3, -7, 5);
  const DistanceTree tree(sheet.s);
  EXPECT_GT(DistanceTreeProbe::tile(tree), sheet.s.size() / 8);  // every leaf is a place
}

// The tree keeps the triangles by shared vertices: each triangle it hands
// back is the surface's bit for bit, even where corners differ only in the
// sign of a zero or in the last bit; and most corners are shared.
TEST(DistanceTree, SharedVerticesGiveBackEveryTriangleExactly) {
  Surface s = test::sphere_surface(0.0, 0.0, 0.0, 1.0, 6);
  const std::size_t n = s.size();
  ASSERT_GT(n, std::size_t(2) << 15);  // more than two of the weld's chunks
  const std::size_t shared = [&] {
    const DistanceTree t(s);
    return DistanceTreeProbe::vertices(t);
  }();
  EXPECT_LT(shared, n * 3 / 4);  // a closed surface has n/2 vertices; 3n with none shared
  // Corners made to differ from their neighbours' copies: -0 for +0 (the
  // sphere's poles and equator hold exact zeros), or one ulp off.
  int signed_zeros = 0;
  for (std::size_t i = 0; i < 9 * n; i += 7) {
    if (s.tri[i] == 0.0) {
      s.tri[i] = -0.0;
      ++signed_zeros;
    } else if (i % 2 == 0) {
      s.tri[i] = std::nextafter(s.tri[i], INFINITY);
    }
  }
  ASSERT_GT(signed_zeros, 10);
  const DistanceTree t(s);
  for (std::int32_t id = 0; id < std::int32_t(n); ++id) {
    const std::array<double, 9> c = t.triangle(id);
    ASSERT_EQ(std::memcmp(c.data(), &s.tri[9 * std::size_t(id)], sizeof c), 0) << id;
  }
  // The walks hand over the same bits.
  const double lo[3] = {-2, -2, -2}, hi[3] = {2, 2, 2};
  std::size_t seen = 0;
  t.any_in_box(lo, hi, [&](std::int32_t id, const double* c) {
    EXPECT_EQ(std::memcmp(c, &s.tri[9 * std::size_t(id)], 9 * sizeof(double)), 0) << id;
    ++seen;
    return false;
  });
  EXPECT_EQ(seen, n);
}

// Points so far off that the float bounds overflow: the walk still finds
// the nearest triangle of an unbounded query.
TEST(DistanceTree, FarPointsStillFindTheNearest) {
  const Surface s = test::sphere_surface(0, 0, 0, 1.0, 2);
  const DistanceTree tree(s);
  for (const double far : {1e10, 1e20, 1e30}) {
    const double p[3] = {far, -0.5 * far, 0.25 * far};
    const DistanceTree::Nearest n = tree.nearest(p);
    ASSERT_GE(n.tri, 0) << far;
    EXPECT_NEAR(n.d2, brute_d2(s, p), 1e-9 * n.d2) << far;
  }
}

TEST(DistanceTree, BodyIndexDistanceAndWithin) {
  const Surface s = test::sphere_surface(0, 0, 0, 1.0, 3);
  BodyIndex idx(s);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-2, 2);
  int inside = 0;
  for (int k = 0; k < 500; ++k) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    const double d = std::sqrt(brute_d2(s, p));
    if (std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) < 0.9) {
      // Inside a convex polyhedron the nearest point lies inside a face,
      // behind it (the surface is oriented outward).
      const DistanceTree::Nearest n = idx.distance_tree().nearest(p);
      EXPECT_TRUE(n.interior) << k;
      EXPECT_LT(n.normal_side, 0) << k;
      ++inside;
    }
    EXPECT_NEAR(idx.distance(p, INFINITY), d, 1e-12);
    EXPECT_EQ(idx.distance(p, 0.5 * d), 0.5 * d);  // beyond the cutoff: the cutoff
    EXPECT_TRUE(idx.within(p, d));
    EXPECT_TRUE(idx.within(p, d * (1 - 1e-15)));  // within() errs on the safe side
    EXPECT_FALSE(idx.within(p, d * (1 - 1e-6) - 1e-9));
  }
  EXPECT_GT(inside, 10);
  const Surface none;
  BodyIndex empty(none);
  const double o[3] = {0, 0, 0};
  EXPECT_EQ(empty.distance(o, 3.0), 3.0);
  EXPECT_FALSE(empty.within(o, 1e9));
}
