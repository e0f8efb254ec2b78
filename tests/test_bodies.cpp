// Bodies beyond a plain surface: placements (and several of them), distance
// bands, the inside level, and the solid fraction against the analytic sphere.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <numbers>

#include "geometry/mask.hpp"
#include "geometry/placement.hpp"
#include "io/mesh_input.hpp"
#include "mesh/measures.hpp"
#include "refine/pipeline.hpp"
#include "support/fixtures.hpp"
#include "support/invariants.hpp"

using namespace immerse;

namespace {

// ASCII STL with 17 significant digits: read back bit for bit.
std::string write_ascii_stl(const Surface& s, const std::string& name) {
  const std::string path = testing::TempDir() + "/" + name;
  std::FILE* f = std::fopen(path.c_str(), "w");
  std::fprintf(f, "solid placed\n");
  for (std::size_t t = 0; t < s.size(); ++t) {
    std::fprintf(f, " facet normal 0 0 0\n  outer loop\n");
    for (int v = 0; v < 3; ++v) {
      const double* p = s.tri.data() + 9 * t + 3 * v;
      std::fprintf(f, "   vertex %.17g %.17g %.17g\n", p[0], p[1], p[2]);
    }
    std::fprintf(f, "  endloop\n endfacet\n");
  }
  std::fprintf(f, "endsolid placed\n");
  std::fclose(f);
  return path;
}

double sphere_distance(const double* p, const double c[3], double r) {
  return std::sqrt((p[0] - c[0]) * (p[0] - c[0]) + (p[1] - c[1]) * (p[1] - c[1]) + (p[2] - c[2]) * (p[2] - c[2])) - r;
}

}  // namespace

TEST(Placement, OrderIsScaleRotateTranslate) {
  Surface s;
  s.tri = {1, 0, 0, 0, 1, 0, 0, 0, 1};
  Placement p;
  p.scale = 2;
  p.axis = {0, 0, 1};
  p.point = {1, 0, 0};
  p.angle = 90;
  p.translate = {0, 0, 5};
  const Surface t = place(s, p);
  // (1,0,0) -> scale (2,0,0) -> rotate 90 deg about z through (1,0,0) -> (1,1,0) -> +z 5.
  EXPECT_NEAR(t.tri[0], 1, 1e-15);
  EXPECT_NEAR(t.tri[1], 1, 1e-15);
  EXPECT_NEAR(t.tri[2], 5, 1e-15);
  // (0,0,1) -> (0,0,2) -> (1,-1,2) -> (1,-1,7).
  EXPECT_NEAR(t.tri[6], 1, 1e-15);
  EXPECT_NEAR(t.tri[7], -1, 1e-15);
  EXPECT_NEAR(t.tri[8], 7, 1e-15);
}

// The command moves the surface it read in place (no copy): the same
// points, bit for bit, as the placed copy, for a rotation with a point off
// the axis, a negative scale (which turns every triangle over, to stay
// outward) and a surface large enough to be moved by several threads.
TEST(Placement, InPlaceEqualsTheCopy) {
  const Surface raw = test::sphere_surface(0.3, -0.2, 0.1, 0.25, 5);
  ASSERT_GT(raw.size(), 10000u);
  for (const double scale : {1.0, -1.5}) {
    Placement p;
    p.scale = scale;
    p.axis = {1, 2, 3};
    p.point = {0.1, 0, 0};
    p.angle = 37;
    p.translate = {1.1, 0.45, 0.52};
    const Surface copy = place(raw, p);
    Surface moved = raw;
    moved = place(std::move(moved), p);
    EXPECT_EQ(copy.tri, moved.tri) << "scale " << scale;
    EXPECT_EQ(copy.file, raw.file);
    EXPECT_NE(copy.tri, raw.tri);
    // Still outward (a negative scale swaps two corners of every
    // triangle): the enclosed volume, by the divergence theorem, is the
    // scaled sphere's.
    double v6 = 0;
    for (std::size_t t = 0; t < moved.size(); ++t) {
      const double* a = &moved.tri[9 * t];
      const double *b = a + 3, *c = a + 6;
      v6 += a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
    }
    const double r = 0.25 * std::fabs(scale);
    EXPECT_NEAR(v6 / 6, 4.0 / 3.0 * M_PI * r * r * r, 0.02 * r * r * r) << "scale " << scale;
  }
}

TEST(Placement, PlacedBodyGivesTheSameMeshAsThePlacedFile) {
  const Surface raw = test::sphere_surface(0, 0, 0, 0.25, 3);
  Placement p;
  p.axis = {1, 2, 3};
  p.point = {0.1, 0, 0};
  p.angle = 37;
  p.translate = {1.1, 0.45, 0.52};
  // Placed in memory, and placed then written to a file and read back.
  const Surface in_memory = place(raw, p);
  const Surface from_file = read_stl(write_ascii_stl(in_memory, "placed.stl"));
  ASSERT_EQ(in_memory.tri, from_file.tri);
  const BodyIndex a(in_memory), b(from_file);
  const CartesianSpec box{{0, 0, 0}, {2, 1, 1}, {8, 4, 4}};
  const RefineResult ra = refine(make_cartesian(box), std::vector<BodyTarget>{{"a", &a, 3}}, {});
  const RefineResult rb = refine(make_cartesian(box), std::vector<BodyTarget>{{"b", &b, 3}}, {});
  EXPECT_EQ(ra.mesh.nodes, rb.mesh.nodes);
  EXPECT_EQ(ra.mesh.xyz, rb.mesh.xyz);
  EXPECT_EQ(ra.mesh.level, rb.mesh.level);
  // And the placement moved the body: the unplaced sphere refines elsewhere.
  const BodyIndex c(raw);
  const RefineResult rc = refine(make_cartesian(box), std::vector<BodyTarget>{{"c", &c, 3}}, {});
  EXPECT_NE(rc.mesh.level, ra.mesh.level);
}

TEST(Placement, SeveralPositionsRefineAroundAllOfThem) {
  const Surface raw = test::sphere_surface(0, 0, 0, 0.15, 3);
  Placement base;
  base.translate = {0.5, 0.5, 0.5};
  const std::vector<Placement> ps = sweep(base, "translate_x", 0.4, 1.6, 4);
  ASSERT_EQ(ps.size(), 4u);
  EXPECT_DOUBLE_EQ(ps[3].translate[0], 1.6);
  const Surface all = place_all(raw, ps);
  ASSERT_EQ(all.size(), 4 * raw.size());
  const BodyIndex idx(all);
  const RefineResult r = refine(make_cartesian({{0, 0, 0}, {2, 1, 1}, {8, 4, 4}}), std::vector<BodyTarget>{{"s", &idx, 2}}, {});
  // Every position's surface lies in cells of level 2: sample its triangles' centroids.
  for (const Placement& p : ps) {
    const Surface one = place(raw, p);
    for (std::size_t t = 0; t < one.size(); t += 7) {
      double g[3];
      for (int d = 0; d < 3; ++d) g[d] = (one.tri[9 * t + d] + one.tri[9 * t + 3 + d] + one.tri[9 * t + 6 + d]) / 3;
      int found = 0;
      for (Index c = 0; c < r.mesh.num_cells(); ++c) {
        double lo[3], hi[3];
        cell_bbox(r.mesh, c, lo, hi);
        if (g[0] > lo[0] && g[0] < hi[0] && g[1] > lo[1] && g[1] < hi[1] && g[2] > lo[2] && g[2] < hi[2]) {
          ++found;
          EXPECT_EQ(r.mesh.level[c], 2);
        }
      }
      EXPECT_LE(found, 1);
    }
  }
}

TEST(Bands, EveryCellWithinTheBandReachesItsLevel) {
  const double c[3] = {1.0, 0.5, 0.5}, R = 0.2;
  const Surface s = test::sphere_surface(c[0], c[1], c[2], R, 3);
  BodyIndex idx(s);
  BodyTarget b{"s", &idx, 3, {{2, 0.15}, {1, 0.35}}, 0, nullptr};
  const RefineResult r = refine(make_cartesian({{0, 0, 0}, {2, 1, 1}, {8, 4, 4}}), std::vector<BodyTarget>{b}, {});
  EXPECT_EQ(test::check_mesh(r.mesh, r.interfaces), std::vector<std::string>{});
  Index in_band2 = 0, in_band1 = 0;
  for (Index k = 0; k < r.mesh.num_cells(); ++k) {
    const Vec3 p = cell_centroid(r.mesh, k);
    // Distance to the triangulated sphere is within 1% of R of the analytic one.
    const double d = std::fabs(sphere_distance(p.data(), c, R));
    if (d <= 0.15 - 0.01 * R) {
      ++in_band2;
      ASSERT_GE(r.mesh.level[k], 2) << k;
    } else if (d <= 0.35 - 0.01 * R) {
      ++in_band1;
      ASSERT_GE(r.mesh.level[k], 1) << k;
    }
  }
  EXPECT_GT(in_band2, 50);
  EXPECT_GT(in_band1, 50);
  // And nothing beyond the outer band (plus a cell's circumradius) is refined.
  for (Index k = 0; k < r.mesh.num_cells(); ++k) {
    const Vec3 p = cell_centroid(r.mesh, k);
    if (std::fabs(sphere_distance(p.data(), c, R)) > 0.35 + 0.25 * std::sqrt(3.0) + 0.01 * R)
      ASSERT_EQ(r.mesh.level[k], 0) << k;
  }
}

TEST(Bands, ABandAroundABodyOutsideTheDomainRefinesNothing) {
  const Surface s = test::sphere_surface(5, 5, 5, 0.2, 2);
  BodyIndex idx(s);
  BodyTarget b{"s", &idx, 2, {{2, 0.01}}, 0, nullptr};
  const RefineResult r = refine(make_cartesian({{0, 0, 0}, {1, 1, 1}, {4, 4, 4}}), std::vector<BodyTarget>{b}, {});
  EXPECT_EQ(r.mesh.num_cells(), 64);
}

TEST(Bands, InsideLevelRefinesTheBodysInterior) {
  const double c[3] = {1.0, 0.5, 0.5}, R = 0.3;
  const Surface s = test::sphere_surface(c[0], c[1], c[2], R, 3);
  const BodyIndex idx(s);
  const WindingNumber w(s);
  BodyTarget b{"s", &idx, 2, {}, 2, &w};
  const RefineResult r = refine(make_cartesian({{0, 0, 0}, {2, 1, 1}, {8, 4, 4}}), std::vector<BodyTarget>{b}, {});
  Index inside = 0;
  for (Index k = 0; k < r.mesh.num_cells(); ++k) {
    const Vec3 p = cell_centroid(r.mesh, k);
    if (sphere_distance(p.data(), c, R) < -0.01 * R) {
      ++inside;
      ASSERT_GE(r.mesh.level[k], 2) << k;
    }
  }
  EXPECT_GT(inside, 8);
}

TEST(SolidFraction, SumsToTheSphereVolume) {
  const double c[3] = {2.0, 0.5, 0.5}, R = 0.3;
  const Surface s = test::sphere_surface(c[0], c[1], c[2], R, 4);
  BodyIndex idx(s);
  const WindingNumber w(s);
  const RefineResult r = refine(test::hybrid_mesh(), std::vector<BodyTarget>{{"s", &idx, 3}}, {});
  const std::vector<BodyQueries> q{{&idx, &w}};
  MaskOptions opt;
  opt.distance = false;
  opt.solid_fraction = true;
  const Mask mk = compute_mask(r.mesh, r.interfaces, q, opt);
  double solid = 0;
  for (Index k = 0; k < r.mesh.num_cells(); ++k) {
    ASSERT_GE(mk.solid_fraction[k], 0);
    ASSERT_LE(mk.solid_fraction[k], 1);
    solid += mk.solid_fraction[k] * cell_volume(r.mesh, k);
  }
  // The triangulated sphere's own volume (divergence theorem).
  double stl = 0;
  for (std::size_t t = 0; t < s.size(); ++t) {
    const double* a = s.tri.data() + 9 * t;
    stl += (a[0] * (a[4] * a[8] - a[5] * a[7]) - a[1] * (a[3] * a[8] - a[5] * a[6]) + a[2] * (a[3] * a[7] - a[4] * a[6])) / 6;
  }
  const double analytic = 4.0 / 3.0 * std::numbers::pi * R * R * R;
  // The method's error against the surface it samples, and against the
  // analytic sphere (which adds the triangulation's own -0.2%).
  EXPECT_NEAR(solid / stl, 1, 1e-3);
  EXPECT_NEAR(solid / analytic, 1, 4e-3);
  std::printf("solid volume %.6f, STL %.6f (%.2e), sphere %.6f (%.2e)\n", solid, stl, solid / stl - 1, analytic,
              solid / analytic - 1);
}
