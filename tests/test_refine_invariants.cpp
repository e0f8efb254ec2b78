// The whole pipeline on the hybrid mesh, distorted, with boxes and bodies:
// every invariant of the output.
#include <gtest/gtest.h>

#include <map>

#include "geometry/body_index.hpp"
#include "mesh/measures.hpp"
#include "refine/pipeline.hpp"
#include "io/mesh_input.hpp"
#include "support/fixtures.hpp"
#include "support/invariants.hpp"

using namespace immerse;

namespace {

struct Case {
  const char* name;
  bool distort;
  int box_level;
  int body_level;
  Criterion crit;
};

class Pipeline : public ::testing::TestWithParam<Case> {};

}  // namespace

TEST_P(Pipeline, OutputSatisfiesEveryInvariant) {
  const Case k = GetParam();
  Mesh m = test::hybrid_mesh();
  if (k.distort) test::distort_interior(m, 0.2, 11);
  const double v0 = test::total_volume(m);
  const auto area0 = test::boundary_area_by_tag(m);
  std::map<Index, double> root_volume0;
  for (Index c = 0; c < m.num_cells(); ++c) root_volume0[m.root[c]] += cell_volume(m, c);
  const Index n0 = m.num_cells();

  const Surface sphere = test::sphere_surface(2.0, 0.5, 0.5, 0.3, 3);
  const BodyIndex index(sphere);
  std::vector<BodyTarget> bodies;
  if (k.body_level > 0) bodies.push_back({"sphere", &index, k.body_level});
  RefineOptions opt;
  if (k.box_level > 0) opt.boxes.push_back({{0.5, 0.1, 0.1}, {1.5, 0.9, 0.9}, k.box_level});
  opt.criterion = k.crit;
  const RefineResult r = refine(std::move(m), bodies, opt);
  const Mesh& out = r.mesh;
  ASSERT_GT(out.num_cells(), n0);

  EXPECT_EQ(test::check_mesh(out, r.interfaces), std::vector<std::string>{});
  EXPECT_NEAR(test::total_volume(out), v0, 1e-12 * v0);
  std::map<Index, double> root_volume;
  for (Index c = 0; c < out.num_cells(); ++c) root_volume[out.root[c]] += cell_volume(out, c);
  ASSERT_EQ(root_volume.size(), root_volume0.size());
  for (const auto& [root, v] : root_volume0) EXPECT_NEAR(root_volume[root], v, 1e-12 * v) << root;
  const auto area = test::boundary_area_by_tag(out);
  ASSERT_EQ(area.size(), area0.size());
  for (std::size_t i = 0; i < area.size(); ++i)
    EXPECT_NEAR(area[i].second, area0[i].second, 1e-12 * area0[i].second) << "tag " << area[i].first;

  // Roots stay contiguous (cells grouped by the input cell they come from).
  Index runs = 1;
  for (Index c = 1; c < out.num_cells(); ++c) runs += out.root[c] != out.root[c - 1];
  EXPECT_EQ(runs, Index(root_volume0.size()));
  const int lmax = std::max(k.box_level, k.body_level);
  for (std::int8_t l : out.level) ASSERT_LE(l, lmax);
}

INSTANTIATE_TEST_SUITE_P(
    Cases, Pipeline,
    ::testing::Values(Case{"box_only", false, 2, 0, Criterion::Exact},
                      Case{"body_only", false, 0, 3, Criterion::Exact},
                      Case{"box_and_body_distorted", true, 1, 3, Criterion::Exact},
                      Case{"bbox_criterion_distorted", true, 1, 2, Criterion::BBox}),
    [](const auto& info) { return std::string(info.param.name); });

TEST(Pipeline, BoxFlagsCellsByCentroid) {
  // 4x1x1 hexes with centroids at x = 0.5, 1.5, 2.5, 3.5; a box over
  // x in [1, 2.6] refines exactly cells 1 and 2 (then balance keeps 2:1).
  Mesh m = make_cartesian({{0, 0, 0}, {4, 1, 1}, {4, 1, 1}});
  RefineOptions opt;
  opt.boxes.push_back({{1.0, -1, -1}, {2.6, 2, 2}, 1});
  const RefineResult r = refine(std::move(m), {}, opt);
  std::map<Index, int> per_root;
  for (Index c = 0; c < r.mesh.num_cells(); ++c) ++per_root[r.mesh.root[c]];
  EXPECT_EQ(per_root, (std::map<Index, int>{{0, 1}, {1, 8}, {2, 8}, {3, 1}}));
}

// A session that keeps the box-refined background and refines a body from
// there (refine_more) makes the mesh one refine() makes: the same nodes,
// cells, boundary, interfaces and adjacency, value for value.
TEST(Pipeline, ContinuingFromTheBoxPassesGivesTheSameMesh) {
  const Surface s = test::sphere_surface(2.4, 0.5, 0.5, 0.3, 3);
  const BodyIndex index(s);
  const std::vector<BodyTarget> bodies{{"sphere", &index, 3, {{2, 0.2}}}};
  RefineOptions opt;
  opt.boxes.push_back({{1.5, 0, 0}, {3.5, 1, 1}, 1});
  const RefineResult once = refine(test::hybrid_mesh(), bodies, opt);
  RefineResult boxes = refine(test::hybrid_mesh(), {}, opt);
  ASSERT_EQ(boxes.passes.size(), 1u);
  const RefineResult more = refine_more(std::move(boxes), bodies, opt);
  ASSERT_EQ(more.passes.size(), once.passes.size());
  ASSERT_GT(once.passes.size(), 2u);
  const Mesh& a = once.mesh;
  const Mesh& b = more.mesh;
  auto same = [](const auto& x, const auto& y) { return std::equal(x.begin(), x.end(), y.begin(), y.end()); };
  EXPECT_TRUE(same(a.xyz, b.xyz));
  EXPECT_TRUE(same(a.nodes, b.nodes));
  EXPECT_TRUE(same(a.offsets, b.offsets));
  EXPECT_TRUE(same(a.type, b.type));
  EXPECT_TRUE(same(a.level, b.level));
  EXPECT_TRUE(same(a.root, b.root));
  EXPECT_TRUE(same(a.boundary.cell, b.boundary.cell));
  EXPECT_TRUE(same(a.boundary.face, b.boundary.face));
  EXPECT_TRUE(same(a.boundary.tag, b.boundary.tag));
  for (int k = 1; k < 4; ++k) {
    EXPECT_TRUE(same(once.interfaces.table(k).master, more.interfaces.table(k).master)) << k;
    EXPECT_TRUE(same(once.interfaces.table(k).nodes, more.interfaces.table(k).nodes)) << k;
    EXPECT_TRUE(same(once.interfaces.table(k).slaves, more.interfaces.table(k).slaves)) << k;
  }
  EXPECT_TRUE(same(once.adjacency.code, more.adjacency.code));
  EXPECT_GT(once.interfaces.size(), 0u);
  EXPECT_EQ(test::check_mesh(b, more.interfaces), std::vector<std::string>{});
}
