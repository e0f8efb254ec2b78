// BodyIndex::crosses, the exact test the refinement and the mask rest on,
// against its definition computed the slow way: a triangle meets the cell
// when it meets one of the tetrahedra of the cell's fan (centroid to each
// face, quadrilaterals fanned around their centre), every triangle against
// every tetrahedron with CGAL's exact test. On distorted hybrid cells (tets,
// pyramids, prisms, hexahedra with non-planar faces) against a sphere and a
// soup of small triangles: the short cuts of crosses() (box walks, the
// plane-side filter, the candidate lists, the orientations that settle a
// triangle against a tetrahedron) must change no answer.
#include <gtest/gtest.h>

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/intersections.h>

#include <algorithm>
#include <random>

#include "geometry/body_index.hpp"
#include "geometry/orientation.hpp"
#include "geometry/triangle_tetra.hpp"
#include "io/mesh_input.hpp"
#include "mesh/measures.hpp"
#include "support/fixtures.hpp"

using namespace immerse;

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using P = K::Point_3;

bool crosses_by_definition(const Mesh& m, Index c, const Surface& s) {
  auto pt = [&](Index n) { return P(m.point(n)[0], m.point(n)[1], m.point(n)[2]); };
  const Vec3 g = cell_centroid(m, c);
  const P o(g[0], g[1], g[2]);
  std::vector<K::Tetrahedron_3> tets;
  Index fn[4];
  for (int f = 0; f < shape(m.type[c]).faces; ++f) {
    const int k = face_nodes(m, c, f, fn);
    if (k == 3) {
      tets.emplace_back(o, pt(fn[0]), pt(fn[1]), pt(fn[2]));
      continue;
    }
    double q[3] = {0, 0, 0};
    for (int j = 0; j < 4; ++j)
      for (int d = 0; d < 3; ++d) q[d] += m.point(fn[j])[d] / 4;
    for (int j = 0; j < 4; ++j) tets.emplace_back(o, P(q[0], q[1], q[2]), pt(fn[j]), pt(fn[(j + 1) % 4]));
  }
  CGAL::Bbox_3 box;
  for (Index n : m.cell_nodes(c)) box += pt(n).bbox();
  for (std::size_t t = 0; t < s.size(); ++t) {
    const double* a = s.tri.data() + 9 * t;
    const K::Triangle_3 tri(P(a[0], a[1], a[2]), P(a[3], a[4], a[5]), P(a[6], a[7], a[8]));
    if (!CGAL::do_overlap(tri.bbox(), box)) continue;  // the fan lies in the corners' box
    for (const auto& tet : tets)
      if (!tet.is_degenerate() && CGAL::do_intersect(tri, tet)) return true;
  }
  return false;
}

}  // namespace

TEST(Crossing, ExactTestMatchesItsDefinitionOnDistortedHybridCells) {
  Mesh m = test::hybrid_mesh();
  test::distort_interior(m, 0.25, 5);
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (Index n = 0; n < m.num_nodes(); ++n)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], m.point(n)[d]);
      hi[d] = std::max(hi[d], m.point(n)[d]);
    }
  // A sphere across the middle, and small random triangles all over.
  const double mid[3] = {(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2};
  Surface s = test::sphere_surface(mid[0], mid[1], mid[2], 0.3 * (hi[1] - lo[1]), 3);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0, 1), small(-0.03, 0.03);
  for (int t = 0; t < 400; ++t) {
    double a[3];
    for (int d = 0; d < 3; ++d) a[d] = lo[d] + u(rng) * (hi[d] - lo[d]);
    for (int v = 0; v < 3; ++v)
      for (int d = 0; d < 3; ++d) s.tri.push_back(a[d] + (v == 0 ? 0.0 : small(rng) * (hi[d] - lo[d])));
  }
  const BodyIndex idx(s);
  std::vector<std::int32_t> all(s.size());
  for (std::size_t t = 0; t < s.size(); ++t) all[t] = std::int32_t(t);
  const std::span<const std::int32_t> among(all);
  int yes = 0, no = 0, types_crossed = 0;
  bool crossed_type[8] = {};
  std::vector<std::uint8_t> want(m.num_cells());
  for (Index c = 0; c < m.num_cells(); ++c) want[c] = crosses_by_definition(m, c, s);
  for (Index c = 0; c < m.num_cells(); ++c) {
    ASSERT_EQ(idx.crosses(m, c, Criterion::Exact), want[c] != 0) << "cell " << c;
    // Given every triangle, the test filters them all by the exact box test:
    // the list the tree's walk gives must be that one.
    std::vector<std::int32_t> every, walked;
    ASSERT_EQ(idx.crosses(m, c, Criterion::Exact, &among, every), want[c] != 0) << "cell " << c << ", with a list";
    idx.touching(m, c, walked);
    ASSERT_EQ(every, walked) << "cell " << c;
    // The crossing counts' candidates hold them all (and perhaps more).
    std::vector<std::int32_t> near;
    idx.near_box(m, c, near);
    std::sort(near.begin(), near.end());
    ASSERT_TRUE(std::includes(near.begin(), near.end(), walked.begin(), walked.end())) << "cell " << c;
    (want[c] ? yes : no) += 1;
    if (want[c] && !crossed_type[int(m.type[c])]) {
      crossed_type[int(m.type[c])] = true;
      ++types_crossed;
    }
  }
  EXPECT_GT(yes, 50);
  EXPECT_GT(no, 50);
  EXPECT_EQ(types_crossed, 4);  // tetrahedra, pyramids, prisms and hexahedra all crossed
}

// The triangle/tetrahedron test behind the fan (geometry/triangle_tetra)
// against CGAL's do_intersect, on corners of a small integer lattice, where
// corners, edges and faces coincide and touch in every way, and on random
// points; the orientation it rests on against CGAL's on the same points and
// on points a few ulps off a plane. Every case the orientations settle
// (an edge through the triangle, the triangle outside a face's plane) must
// agree with CGAL, and each kind must occur.
TEST(Crossing, TriangleTetraTestMatchesCgal) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> lattice(0, 3);
  std::uniform_real_distribution<double> u(0, 3);
  int settled[3] = {0, 0, 0};
  for (int k = 0; k < 60000; ++k) {
    const bool on_lattice = k % 3 != 0;
    auto point = [&] { return on_lattice ? P(lattice(rng), lattice(rng), lattice(rng)) : P(u(rng), u(rng), u(rng)); };
    const P v[4] = {point(), point(), point(), point()};
    if (CGAL::orientation(v[0], v[1], v[2], v[3]) == CGAL::COPLANAR) continue;
    const K::Triangle_3 t(point(), point(), point());
    if (t.is_degenerate()) continue;
    std::int8_t side[4];
    for (int i = 0; i < 4; ++i) side[i] = std::int8_t(CGAL::orientation(t[0], t[1], t[2], v[i]));
    const P* const pv[4] = {&v[0], &v[1], &v[2], &v[3]};
    const bool want = CGAL::do_intersect(t, K::Tetrahedron_3(v[0], v[1], v[2], v[3]));
    const Contact c = triangle_tetra_contact(t, pv, CGAL::orientation(v[0], v[1], v[2], v[3]), side);
    ++settled[int(c)];
    if (c != Contact::Unsure) ASSERT_EQ(c == Contact::Meets, want) << "case " << k;
    ASSERT_EQ(triangle_meets_tetra(t, pv, CGAL::orientation(v[0], v[1], v[2], v[3]), side), want) << "case " << k;
    for (int i = 0; i < 4; ++i) ASSERT_EQ(immerse::orientation(t[0], t[1], t[2], v[i]), CGAL::orientation(t[0], t[1], t[2], v[i]));
  }
  EXPECT_GT(settled[int(Contact::Meets)], 3000);
  EXPECT_GT(settled[int(Contact::Misses)], 3000);
  EXPECT_GT(settled[int(Contact::Unsure)], 3000);
  // Points a few ulps off the plane z = x + y (or on it): only the exact
  // predicate sees the side; the doubles' bound must leave it to it.
  std::uniform_real_distribution<double> w(-1, 1);
  for (int k = 0; k < 20000; ++k) {
    const P a(w(rng), w(rng), 0), b(w(rng), w(rng), 0), c(w(rng), w(rng), 0);
    const P pa(a.x(), a.y(), a.x() + a.y()), pb(b.x(), b.y(), b.x() + b.y()), pc(c.x(), c.y(), c.x() + c.y());
    const double x = w(rng), y = w(rng);
    double z = x + y;
    for (int s = k % 5; s > 0; --s) z = std::nextafter(z, k % 2 ? INFINITY : -INFINITY);
    const P q(x, y, z);
    ASSERT_EQ(immerse::orientation(pa, pb, pc, q), CGAL::orientation(pa, pb, pc, q)) << "case " << k;
  }
  // Far from the origin, where the differences the bound is for are
  // rounded: a lattice of spacing 0.1 about 1e6 (its points no longer on
  // exact planes), and triangles whose corners lie a few ulps off a face's
  // plane of the tetrahedron, on both sides: the face rule's boundary.
  for (int k = 0; k < 20000; ++k) {
    auto far = [&] { return P(1e6 + 0.1 * lattice(rng), 1e6 + 0.1 * lattice(rng), 1e6 + 0.1 * lattice(rng)); };
    P v[4] = {far(), far(), far(), far()};
    K::Triangle_3 t(far(), far(), far());
    if (k % 2) {  // the unit corner tetrahedron, the triangle about its face z = 0
      v[0] = P(0, 0, 0), v[1] = P(1, 0, 0), v[2] = P(0, 1, 0), v[3] = P(0, 0, 1);
      auto off = [&](double x, double y) {
        double z = 0;
        for (int s = lattice(rng); s > 0; --s) z = std::nextafter(z, k % 4 == 1 ? INFINITY : -INFINITY);
        return P(x, y, z);
      };
      t = K::Triangle_3(off(u(rng) - 1, u(rng) - 1), off(u(rng) - 1, u(rng) - 1), off(u(rng) - 1, u(rng) - 1));
    }
    if (CGAL::orientation(v[0], v[1], v[2], v[3]) == CGAL::COPLANAR || t.is_degenerate()) continue;
    std::int8_t side[4];
    for (int i = 0; i < 4; ++i) side[i] = std::int8_t(CGAL::orientation(t[0], t[1], t[2], v[i]));
    const P* const pv[4] = {&v[0], &v[1], &v[2], &v[3]};
    const bool want = CGAL::do_intersect(t, K::Tetrahedron_3(v[0], v[1], v[2], v[3]));
    const Contact c = triangle_tetra_contact(t, pv, CGAL::orientation(v[0], v[1], v[2], v[3]), side);
    if (c != Contact::Unsure) ASSERT_EQ(c == Contact::Meets, want) << "far case " << k;
    ASSERT_EQ(triangle_meets_tetra(t, pv, CGAL::orientation(v[0], v[1], v[2], v[3]), side), want) << "far case " << k;
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 3; ++j)
        ASSERT_EQ(immerse::orientation(v[i], v[(i + 1) % 4], t[j], t[(j + 1) % 3]),
                  CGAL::orientation(v[i], v[(i + 1) % 4], t[j], t[(j + 1) % 3]))
            << "far case " << k;
  }
}

// The crossing counts' edge orientations from per-triangle minors
// (geometry/orientation.hpp, EdgeMinors) against CGAL::orientation(a, x,
// t_k, t_k+1): every sign the doubles decide must be CGAL's, and where it
// is 0 they must decide none. On a small lattice (segments through edges
// and corners), on a lattice about 1e6, on segments whose end lies a few
// ulps off an edge's plane, and with coordinates so small that the
// products underflow: only the guard keeps the doubles out there.
TEST(Crossing, EdgeMinorsMatchCgal) {
  std::mt19937 rng(23);
  std::uniform_int_distribution<int> lattice(0, 3), ulps(0, 4);
  std::uniform_real_distribution<double> w(-1, 1);
  int decided = 0, open = 0;
  auto check = [&](const P& a, const P& x, const P t[3], int k) {
    const double pa[3] = {a.x(), a.y(), a.z()};
    const double tri[9] = {t[0].x(), t[0].y(), t[0].z(), t[1].x(), t[1].y(), t[1].z(), t[2].x(), t[2].y(), t[2].z()};
    const double dir[3] = {x.x() - a.x(), x.y() - a.y(), x.z() - a.z()};
    const EdgeMinors em(pa, tri);
    for (int e = 0; e < 3; ++e) {
      const CGAL::Orientation want = CGAL::orientation(a, x, t[e], t[(e + 1) % 3]);
      CGAL::Orientation o;
      if (!(em.tiny || has_tiny(dir)) && em.sign(e, dir, o)) {
        ASSERT_NE(want, CGAL::COPLANAR) << "case " << k << ", edge " << e;
        ASSERT_EQ(o, want) << "case " << k << ", edge " << e;
        ++decided;
      } else {
        ++open;
      }
    }
  };
  for (int k = 0; k < 60000; ++k) {
    const int kind = k % 4;
    P a, x, t[3];
    if (kind == 0) {
      auto pt = [&] { return P(lattice(rng), lattice(rng), lattice(rng)); };
      a = pt(), x = pt(), t[0] = pt(), t[1] = pt(), t[2] = pt();
    } else if (kind == 1) {
      auto pt = [&] { return P(1e6 + 0.1 * lattice(rng), 1e6 + 0.1 * lattice(rng), 1e6 + 0.1 * lattice(rng)); };
      a = pt(), x = pt(), t[0] = pt(), t[1] = pt(), t[2] = pt();
    } else if (kind == 2) {
      // x on the plane through a and the edge t0-t1 (z = 0), nudged.
      a = P(w(rng), w(rng), 0), t[0] = P(w(rng), w(rng), 0), t[1] = P(w(rng), w(rng), 0), t[2] = P(w(rng), w(rng), 1);
      double z = 0;
      for (int s = ulps(rng); s > 0; --s) z = std::nextafter(z, k % 8 == 2 ? INFINITY : -INFINITY);
      x = P(w(rng), w(rng), z);
    } else {
      // Each coordinate 0, in (-1, 1), or a few ulps off 0: products of
      // those fall among the subnormals, rounded to a few bits, and the
      // bound's relative error fails (without the guard about 1 % of these
      // signs come out wrong).
      std::uniform_int_distribution<int> pick(0, 2);
      auto coord = [&] {
        const int m = pick(rng);
        if (m < 2) return m == 0 ? w(rng) : 0.0;
        double v = 0;
        for (int s = 1 + ulps(rng); s > 0; --s) v = std::nextafter(v, w(rng) > 0 ? INFINITY : -INFINITY);
        return v;
      };
      auto pt = [&] { return P(coord(), coord(), coord()); };
      a = pt(), x = pt(), t[0] = pt(), t[1] = pt(), t[2] = pt();
    }
    check(a, x, t, k);
    if (::testing::Test::HasFatalFailure()) return;
  }
  EXPECT_GT(decided, 60000);
  EXPECT_GT(open, 10000);
}

// Axis-aligned hexahedra take the box test, stopping at the first triangle
// that meets the box.
TEST(Crossing, BoxCellsStopAtTheFirstTriangle) {
  const Surface s = test::sphere_surface(0.5, 0.5, 0.5, 0.31, 3);
  const Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {9, 9, 9}});
  const BodyIndex idx(s);
  int yes = 0;
  for (Index c = 0; c < m.num_cells(); ++c) {
    const bool want = crosses_by_definition(m, c, s);
    ASSERT_EQ(idx.crosses(m, c, Criterion::Exact), want) << c;
    yes += want;
  }
  EXPECT_GT(yes, 50);
  EXPECT_LT(yes, m.num_cells() / 2);
}

// The seeds' winding numbers, counted along an axis from outside the body:
// 1 inside a sphere, 0 outside, 2 inside two nested spheres of the same
// orientation; false where every axis meets a corner (the centre of an
// octahedron with its corners on the axes), so that the mask queries.
TEST(Crossing, WindingFromOutsideCountsAlongAnAxis) {
  Surface s = test::sphere_surface(0.5, 0.5, 0.5, 0.3, 3);
  const BodyIndex one(s);
  const Surface inner = test::sphere_surface(0.5, 0.5, 0.5, 0.1, 2);
  s.tri.insert(s.tri.end(), inner.tri.begin(), inner.tri.end());
  const BodyIndex nested(s);
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-0.2, 1.2);
  int counted = 0;
  for (int k = 0; k < 500; ++k) {
    const double p[3] = {u(rng), u(rng), u(rng)};
    const double r = std::sqrt((p[0] - 0.5) * (p[0] - 0.5) + (p[1] - 0.5) * (p[1] - 0.5) + (p[2] - 0.5) * (p[2] - 0.5));
    if (std::fabs(r - 0.3) < 0.02 || std::fabs(r - 0.1) < 0.02) continue;  // the polyhedra lie within the spheres
    int w = -1;
    ASSERT_TRUE(one.winding_from_outside(p, w)) << k;
    EXPECT_EQ(w, r < 0.3 ? 1 : 0) << k;
    ASSERT_TRUE(nested.winding_from_outside(p, w)) << k;
    EXPECT_EQ(w, r < 0.1 ? 2 : r < 0.3 ? 1 : 0) << k;
    ++counted;
  }
  EXPECT_GT(counted, 300);

  Surface oct;
  const double v[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int a : {0, 1})
    for (int b : {2, 3})
      for (int c : {4, 5}) {
        // Outward: (v_b - v_a) x (v_c - v_a) along the octant's diagonal.
        const bool flip = (a == 1) != (b == 3) != (c == 5);
        for (int i : {a, flip ? c : b, flip ? b : c}) oct.tri.insert(oct.tri.end(), v[i], v[i] + 3);
      }
  const BodyIndex o(oct);
  const double centre[3] = {0, 0, 0}, off[3] = {0.1, 0.2, 0.05};
  int w = -1;
  EXPECT_FALSE(o.winding_from_outside(centre, w));
  ASSERT_TRUE(o.winding_from_outside(off, w));
  EXPECT_EQ(w, 1);
}
