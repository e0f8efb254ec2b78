// In-plane refinement of one-layer extruded meshes: the output stays one cell
// thick, volume and boundary area per patch are conserved, every face is
// closed counting Quad2Quad, 2:1 holds, and the mesh checks reject what is
// not one layer.
#include <gtest/gtest.h>

#include <set>

#include "core/error.hpp"
#include "geometry/body_index.hpp"
#include "geometry/surface.hpp"
#include "io/mesh_input.hpp"
#include "mesh/measures.hpp"
#include "refine/extruded.hpp"
#include "refine/pipeline.hpp"
#include "support/fixtures.hpp"
#include "support/invariants.hpp"

using namespace immerse;

namespace {

// Checks the invariants of an in-plane refinement of `m` around `s`.
RefineResult refine_in_plane(Mesh m, const Surface& s, int level, int axis) {
  const double v0 = test::total_volume(m);
  const auto area0 = test::boundary_area_by_tag(m);
  EXPECT_EQ(detect_extruded_axis(m), axis);
  prepare_extruded(m, axis, "test");
  const BodyIndex idx(s);
  RefineOptions opt;
  opt.split = SplitKind::InPlane;
  RefineResult r = refine(std::move(m), std::vector<BodyTarget>{{"b", &idx, level}}, opt);
  const Mesh& out = r.mesh;
  EXPECT_EQ(test::check_mesh(out, r.interfaces), std::vector<std::string>{});
  EXPECT_NEAR(test::total_volume(out), v0, 1e-12 * v0);
  const auto area = test::boundary_area_by_tag(out);
  EXPECT_EQ(area.size(), area0.size());
  for (std::size_t i = 0; i < area.size() && i < area0.size(); ++i)
    EXPECT_NEAR(area[i].second, area0[i].second, 1e-11 * area0[i].second) << "tag " << area[i].first;
  // One cell thick everywhere: the nodes sit on the two span planes only, and
  // the result is again a one-layer extrusion along the same axis.
  std::set<double> span;
  for (Index n = 0; n < out.num_nodes(); ++n) span.insert(out.point(n)[axis]);
  EXPECT_EQ(span.size(), 2u);
  EXPECT_EQ(detect_extruded_axis(out), axis);
  EXPECT_GT(r.interfaces.quad2quad.size(), 0u);
  EXPECT_EQ(r.interfaces.tri4tri.size() + r.interfaces.quad4quad.size(), 0u);
  int lmax = 0;
  for (std::int8_t l : out.level) lmax = std::max<int>(lmax, l);
  EXPECT_EQ(lmax, level);
  return r;
}

}  // namespace

TEST(Extruded, CartesianSlabAroundASphere) {
  const Surface s = test::sphere_surface(0.5, 0.5, 0.5, 0.3, 3);
  const RefineResult r = refine_in_plane(make_cartesian({{0, 0, 0}, {1, 1, 1}, {8, 1, 8}}), s, 3, 1);
  // Four children per split, never eight.
  for (CellType t : r.mesh.type) ASSERT_EQ(t, CellType::Hex);
}

TEST(Extruded, PaperLikeDiskBackgroundAroundACylinder) {
  // Quadrilaterals and triangles extruded one layer in y: hexahedra and prisms.
  const Mesh m = read_gmsh(test::source_path("examples/cylinder2d/background.geo"));
  std::set<CellType> types(m.type.begin(), m.type.end());
  EXPECT_EQ(types, (std::set<CellType>{CellType::Prism, CellType::Hex}));
  const Surface cyl = read_stl(test::source_path("examples/cylinder2d/cylinder.stl"));
  const RefineResult r = refine_in_plane(m, cyl, 5, 1);
  // Cells the cylinder crosses are at level 5: those whose centre is within
  // a quarter of a finest cell of the circle.
  const double h5 = 1.0 / 32;
  Index near = 0;
  for (Index c = 0; c < r.mesh.num_cells(); ++c) {
    const Vec3 p = cell_centroid(r.mesh, c);
    if (std::fabs(std::hypot(p[0], p[2]) - 0.5) < 0.25 * h5) {
      ++near;
      ASSERT_EQ(r.mesh.level[c], 5) << c;
    }
  }
  EXPECT_GT(near, 20);
}

TEST(Extruded, WhatIsNotOneLayerIsRejected) {
  Mesh two = make_cartesian({{0, 0, 0}, {1, 1, 1}, {4, 2, 4}});
  EXPECT_EQ(detect_extruded_axis(two), -1);
  try {
    prepare_extruded(two, 1, "two.msh");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than one layer"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("two.msh"), std::string::npos);
  }
  Mesh tets = test::hybrid_mesh();
  try {
    prepare_extruded(tets, 2, "hybrid.geo");
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("prisms and hexahedra only"), std::string::npos) << e.what();
  }
}

TEST(Extruded, ReorientsHexahedraWhateverTheirSpanDirection) {
  // The same slab with the span along x and along z: still one layer.
  const Surface sx = test::sphere_surface(0.5, 0.5, 0.5, 0.3, 3);
  refine_in_plane(make_cartesian({{0, 0, 0}, {1, 1, 1}, {1, 8, 8}}), sx, 2, 0);
  refine_in_plane(make_cartesian({{0, 0, 0}, {1, 1, 1}, {8, 8, 1}}), sx, 2, 2);
}

TEST(Extruded, PaperLikeDiskBackgroundAroundANaca0012) {
  // examples/naca2d: chord 1, leading edge at x = -0.5, to level 13
  // (smallest cell 1/2^13 = 1.2e-4 in the plane; the paper: about 1.6e-4).
  const Mesh m = read_gmsh(test::source_path("examples/cylinder2d/background.geo"));
  Surface s = read_stl(test::source_path("examples/naca2d/naca0012.stl"));
  for (std::size_t i = 0; i < s.tri.size(); i += 3) s.tri[i] -= 0.5;
  const RefineResult r = refine_in_plane(m, s, 13, 1);
  double hmin = INFINITY;
  for (Index c = 0; c < r.mesh.num_cells(); ++c) {
    double lo[3], hi[3];
    cell_bbox(r.mesh, c, lo, hi);
    hmin = std::min(hmin, std::min(hi[0] - lo[0], hi[2] - lo[2]));
  }
  EXPECT_NEAR(hmin, 1.0 / 8192, 1e-9);
  std::printf("NACA0012 level 13: %lld cells, Quad2Quad %zu\n", (long long)r.mesh.num_cells(), r.interfaces.quad2quad.size());
}
