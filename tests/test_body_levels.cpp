// Body refinement reaches every cell the surface crosses: points sampled on
// the triangles are located by brute force, independently of the body's tree.
#include <gtest/gtest.h>

#include "geometry/body_index.hpp"
#include "mesh/measures.hpp"
#include "refine/pipeline.hpp"
#include "io/mesh_input.hpp"
#include "support/cell_location.hpp"
#include "support/fixtures.hpp"
#include "support/invariants.hpp"

using namespace immerse;

namespace {

// Every sample on the surface lies in a cell at least at `level`.
void expect_levels(const Mesh& m, const Surface& s, int level, int samples, double min_located = 0.5) {
  const test::LevelSamples r = test::sample_surface_levels(m, s, level, samples, 5);
  EXPECT_EQ(r.below, 0) << r.first;
  // Points outside the domain or on cell faces are not located.
  EXPECT_GT(r.located, min_located * samples);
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
  // The first body pass queries the cells whose box meets the body's box;
  // after it only children of split cells are queried.
  Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {16, 16, 16}});
  const Surface s = test::sphere_surface(0.5, 0.5, 0.5, 0.3, 3);
  double blo[3] = {INFINITY, INFINITY, INFINITY}, bhi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::size_t k = 0; k < s.tri.size(); ++k) {
    blo[k % 3] = std::min(blo[k % 3], s.tri[k]);
    bhi[k % 3] = std::max(bhi[k % 3], s.tri[k]);
  }
  const double h = 1.0 / 16;
  Index near_strict = 0, near_loose = 0;
  for (int i = 0; i < 16; ++i)
    for (int j = 0; j < 16; ++j)
      for (int k = 0; k < 16; ++k) {
        const int ijk[3] = {i, j, k};
        double gap2 = 0;
        for (int d = 0; d < 3; ++d) {
          const double g = std::max({blo[d] - (ijk[d] + 1) * h, ijk[d] * h - bhi[d], 0.0});
          gap2 += g * g;
        }
        near_strict += gap2 == 0;
        near_loose += std::sqrt(gap2) <= 1e-6;
      }
  const BodyIndex index(s);
  const std::vector<BodyTarget> bodies{{"sphere", &index, 3}};
  const RefineResult r = refine(std::move(m), bodies, {});
  ASSERT_EQ(r.passes.size(), 3u);
  EXPECT_GE(r.passes[0].candidates, near_strict);
  EXPECT_LE(r.passes[0].candidates, near_loose);
  EXPECT_LT(r.passes[0].candidates, 16 * 16 * 16);  // the corners of the box are not queried
  for (std::size_t i = 1; i < r.passes.size(); ++i)
    EXPECT_EQ(r.passes[i].candidates, 8 * (r.passes[i - 1].flagged + r.passes[i - 1].balanced));
}
