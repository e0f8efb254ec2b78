// Body refinement reaches every cell the surface crosses: points sampled on
// the triangles are located by brute force, independently of the AABB tree.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "geometry/body_index.hpp"
#include "mesh/measures.hpp"
#include "refine/pipeline.hpp"
#include "io/mesh_input.hpp"
#include "support/fixtures.hpp"
#include "support/invariants.hpp"

using namespace immerse;

namespace {

using V = std::array<double, 3>;

double det3(const V& a, const V& b, const V& c) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}
V minus(const double* a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V minus(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// Is p inside tetrahedron (a,b,c,d) with a relative margin?
bool in_tet(const V& p, const V& a, const V& b, const V& c, const V& d, double margin) {
  const double vol = det3(minus(b, a), minus(c, a), minus(d, a));
  const double l1 = det3(minus(b, p), minus(c, p), minus(d, p)) / vol;
  const double l2 = det3(minus(a, p), minus(d, p), minus(c, p)) / vol;
  const double l3 = det3(minus(a, p), minus(b, p), minus(d, p)) / vol;
  const double l4 = 1 - l1 - l2 - l3;
  return l1 > margin && l2 > margin && l3 > margin && l4 > margin;
}

// Point strictly inside cell c (planar faces assumed): a fan of tetrahedra
// from the centroid over each face, quads split through their centre.
bool in_cell(const Mesh& m, Index c, const V& p, double margin) {
  const Vec3 o = cell_centroid(m, c);
  const ShapeDef& s = shape(m.type[c]);
  for (int f = 0; f < s.faces; ++f) {
    Index fn[4];
    const int n = face_nodes(m, c, f, fn);
    auto P = [&](Index i) { const double* q = m.point(i); return V{q[0], q[1], q[2]}; };
    if (n == 3) {
      if (in_tet(p, o, P(fn[0]), P(fn[1]), P(fn[2]), margin)) return true;
      continue;
    }
    V q{0, 0, 0};
    for (int k = 0; k < 4; ++k)
      for (int d = 0; d < 3; ++d) q[d] += m.point(fn[k])[d] / 4;
    for (int k = 0; k < 4; ++k)
      if (in_tet(p, o, q, P(fn[k]), P(fn[(k + 1) % 4]), margin)) return true;
  }
  return false;
}

// Every sample on the surface lies in a cell at least at `level`.
void expect_levels(const Mesh& m, const Surface& s, int level, int samples, double min_located = 0.5) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<std::size_t> tri(0, s.size() - 1);
  std::vector<std::array<double, 6>> box(m.num_cells());
  for (Index c = 0; c < m.num_cells(); ++c) cell_bbox(m, c, box[c].data(), box[c].data() + 3);
  int located = 0;
  for (int i = 0; i < samples; ++i) {
    const double* t = s.tri.data() + 9 * tri(rng);
    double a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    V p;
    for (int d = 0; d < 3; ++d) p[d] = t[d] + a * (t[3 + d] - t[d]) + b * (t[6 + d] - t[d]);
    for (Index c = 0; c < m.num_cells(); ++c) {
      const auto& bx = box[c];
      if (p[0] < bx[0] || p[1] < bx[1] || p[2] < bx[2] || p[0] > bx[3] || p[1] > bx[4] || p[2] > bx[5]) continue;
      if (!in_cell(m, c, p, 1e-9)) continue;
      ++located;
      EXPECT_GE(m.level[c], level) << "sample " << i << " in cell " << c;
    }
  }
  // Points outside the domain or on cell faces are not located.
  EXPECT_GT(located, min_located * samples);
}

}  // namespace

TEST(BodyLevels, SphereInHybridMesh) {
  Mesh m = test::hybrid_mesh();
  const Surface s = test::sphere_surface(2.0, 0.5, 0.5, 0.3, 3);
  const BodyIndex index(s);
  const std::vector<BodyTarget> bodies{{"sphere", &index, 3}};
  const RefineResult r = refine(std::move(m), bodies, {});
  expect_levels(r.mesh, s, 3, 3000);
  for (std::int8_t l : r.mesh.level) ASSERT_LE(l, 3);
}

TEST(BodyLevels, OneLargeTriangleReachesEveryCellItCuts) {
  // A single triangle much larger than the cells: the paper's search radius
  // of ten element sizes would miss most of it.
  Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {6, 6, 6}});
  Surface s;
  s.tri = {-0.5, -0.5, 0.13, 2.5, -0.5, 0.77, -0.5, 2.5, 0.61};
  const BodyIndex index(s);
  const std::vector<BodyTarget> bodies{{"plane", &index, 2}};
  const RefineResult r = refine(std::move(m), bodies, {});
  expect_levels(r.mesh, s, 2, 2000, 0.2);  // most of the triangle is outside
  EXPECT_EQ(test::check_mesh(r.mesh, r.interfaces), std::vector<std::string>{});
}

TEST(BodyLevels, TwoBodiesEachToItsOwnLevel) {
  Mesh m = make_cartesian({{0, 0, 0}, {2, 1, 1}, {8, 4, 4}});
  const Surface a = test::sphere_surface(0.5, 0.5, 0.5, 0.2, 2);
  const Surface b = test::sphere_surface(1.5, 0.5, 0.5, 0.2, 2);
  const BodyIndex ia(a), ib(b);
  const std::vector<BodyTarget> bodies{{"a", &ia, 1}, {"b", &ib, 3}};
  const RefineResult r = refine(std::move(m), bodies, {});
  expect_levels(r.mesh, a, 1, 500);
  expect_levels(r.mesh, b, 3, 500);
  // Cells near a only (x < 1) never go past level 1 + balance: at most 2.
  for (Index c = 0; c < r.mesh.num_cells(); ++c)
    if (cell_centroid(r.mesh, c)[0] < 0.75) ASSERT_LE(r.mesh.level[c], 1);
}

TEST(BodyLevels, BBoxCriterionFlagsASuperset) {
  // On tetrahedra the bounding box over-approximates the cell: the paper's
  // test refines more cells than the exact one.
  Mesh m = test::hybrid_mesh();
  const Surface s = test::sphere_surface(2.5, 0.5, 0.5, 0.3, 3);
  const BodyIndex index(s);
  const std::vector<BodyTarget> bodies{{"sphere", &index, 2}};
  RefineOptions exact, bbox;
  bbox.criterion = Criterion::BBox;
  const RefineResult re = refine(m, bodies, exact);
  const RefineResult rb = refine(std::move(m), bodies, bbox);
  EXPECT_GT(rb.passes.at(0).flagged, re.passes.at(0).flagged);
  EXPECT_GT(rb.mesh.num_cells(), re.mesh.num_cells());
  EXPECT_EQ(test::check_mesh(rb.mesh, rb.interfaces), std::vector<std::string>{});
}

TEST(BodyLevels, QueriesFollowTheSurface) {
  // After the first body pass only children of crossed cells are queried.
  Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {16, 16, 16}});
  const Surface s = test::sphere_surface(0.5, 0.5, 0.5, 0.3, 3);
  const BodyIndex index(s);
  const std::vector<BodyTarget> bodies{{"sphere", &index, 3}};
  const RefineResult r = refine(std::move(m), bodies, {});
  ASSERT_EQ(r.passes.size(), 3u);
  EXPECT_EQ(r.passes[0].candidates, 16 * 16 * 16);
  for (std::size_t i = 1; i < r.passes.size(); ++i)
    EXPECT_EQ(r.passes[i].candidates, 8 * r.passes[i - 1].flagged);
}
