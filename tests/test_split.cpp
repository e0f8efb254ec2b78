// Split passes on whole meshes: exact cell counts under uniform refinement,
// shared nodes created once, and random flagging kept 2:1 by the balance.
#include <gtest/gtest.h>

#include <map>
#include <random>

#include "core/error.hpp"
#include "mesh/face_match.hpp"
#include "refine/adjacency.hpp"
#include "refine/balance.hpp"
#include "refine/pipeline.hpp"
#include "refine/split.hpp"
#include "io/mesh_input.hpp"
#include "support/fixtures.hpp"
#include "support/invariants.hpp"

using namespace immerse;

namespace {

std::map<CellType, Index> counts(const Mesh& m) {
  std::map<CellType, Index> n;
  for (CellType t : m.type) ++n[t];
  return n;
}

Mesh refine_all(const Mesh& m, Midpoints& mids) {
  std::vector<std::uint8_t> flag(m.num_cells(), 1);
  return split_cells(m, flag, mids);
}

}  // namespace

TEST(UniformRefinement, ExactCountsOnMixedMesh) {
  Mesh m = test::hybrid_mesh();
  auto n = counts(m);
  ASSERT_GT(n[CellType::Tet], 0);
  ASSERT_GT(n[CellType::Pyramid], 0);
  ASSERT_GT(n[CellType::Prism], 0);
  ASSERT_GT(n[CellType::Hex], 0);
  Midpoints mids;
  for (int level = 1; level <= 2; ++level) {
    // A pyramid gives 6 pyramids and 4 tetrahedra; the others 8 of their kind.
    std::map<CellType, Index> want{{CellType::Tet, 8 * n[CellType::Tet] + 4 * n[CellType::Pyramid]},
                                   {CellType::Pyramid, 6 * n[CellType::Pyramid]},
                                   {CellType::Prism, 8 * n[CellType::Prism]},
                                   {CellType::Hex, 8 * n[CellType::Hex]}};
    m = refine_all(m, mids);
    EXPECT_EQ(counts(m), want) << "level " << level;
    n = want;
    for (std::int8_t l : m.level) ASSERT_EQ(l, level);
    // Uniform refinement is conforming: no interfaces, every face closed.
    const Interfaces ifs = build_interfaces(m, mids, false);
    EXPECT_EQ(ifs.tri4tri.size() + ifs.quad4quad.size(), 0u);
    EXPECT_EQ(test::check_mesh(m, ifs), std::vector<std::string>{});
  }
}

TEST(UniformRefinement, NodesAreSharedNotDuplicated) {
  // A 2x2x2 box of hexahedra refined once is a 4x4x4 grid: 125 nodes.
  CartesianSpec s{{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  Midpoints mids;
  const Mesh m = refine_all(make_cartesian(s), mids);
  EXPECT_EQ(m.num_cells(), 64);
  EXPECT_EQ(m.num_nodes(), 125);
}

TEST(SplitOrder, NeighbourRefinedLaterReusesHangingNodes) {
  // Refine one cell, then its neighbour: the shared face becomes conforming
  // again with the same midpoint nodes, found by topology.
  CartesianSpec s{{0, 0, 0}, {2, 1, 1}, {2, 1, 1}};
  Mesh m = make_cartesian(s);
  Midpoints mids;
  std::vector<std::uint8_t> first{1, 0};
  m = split_cells(m, first, mids);
  Interfaces ifs = build_interfaces(m, mids, false);
  ASSERT_EQ(ifs.quad4quad.size(), 1u);
  EXPECT_EQ(test::check_mesh(m, ifs), std::vector<std::string>{});
  const Index nodes_before = m.num_nodes();
  std::vector<std::uint8_t> second(m.num_cells(), 0);
  second.back() = 1;  // the unsplit cell is last (cells keep their order)
  m = split_cells(m, second, mids);
  // A hex split makes 19 nodes (12 edges, 6 faces, 1 centre); the shared
  // face's 4 edge midpoints and centre exist already: 14 new nodes.
  EXPECT_EQ(m.num_nodes() - nodes_before, 14);
  ifs = build_interfaces(m, mids, false);
  EXPECT_EQ(ifs.quad4quad.size(), 0u);
  EXPECT_EQ(test::check_mesh(m, ifs), std::vector<std::string>{});
}

// Random flags on the hybrid mesh, several passes: the balance keeps 2:1 and
// the result is closed with every interface in the paper's numbering.
TEST(Balance, RandomFlaggingStaysTwoToOne) {
  for (unsigned seed : {1u, 2u, 3u}) {
    Mesh m = test::hybrid_mesh();
    test::distort_interior(m, 0.15, seed);
    const double v0 = test::total_volume(m);
    const auto area0 = test::boundary_area_by_tag(m);
    Midpoints mids;
    Interfaces ifs;
    std::mt19937 rng(seed);
    Index total_balanced = 0;
    for (int pass = 0; pass < 3; ++pass) {
      std::vector<std::uint8_t> flag(m.num_cells(), 0);
      std::bernoulli_distribution pick(pass == 0 ? 0.02 : 0.05);
      for (auto& f : flag) f = pick(rng);
      // Concentrate later passes on already fine cells, to force chains.
      if (pass > 0)
        for (Index c = 0; c < m.num_cells(); ++c)
          if (m.level[c] == pass && pick(rng)) flag[c] = 1;
      total_balanced += balance_flags(ifs, flag);
      m = split_cells(m, flag, mids);
      ifs = build_interfaces(m, mids, false);
      const auto bad = test::check_mesh(m, ifs);
      ASSERT_EQ(bad, std::vector<std::string>{}) << "seed " << seed << " pass " << pass;
    }
    EXPECT_GT(total_balanced, 0) << "the balance was never exercised";
    EXPECT_GT(ifs.tri4tri.size(), 0u);
    EXPECT_GT(ifs.quad4quad.size(), 0u);
    EXPECT_NEAR(test::total_volume(m), v0, 1e-12 * v0);
    const auto area = test::boundary_area_by_tag(m);
    ASSERT_EQ(area.size(), area0.size());
    for (std::size_t i = 0; i < area.size(); ++i) {
      EXPECT_EQ(area[i].first, area0[i].first);
      EXPECT_NEAR(area[i].second, area0[i].second, 1e-12 * area0[i].second) << "tag " << area[i].first;
    }
  }
}

TEST(Balance, WithoutBalanceLevelJumpsAppear) {
  // The same refinement without balance must break 2:1 somewhere: proves the
  // check above can fail.
  CartesianSpec s{{0, 0, 0}, {3, 1, 1}, {3, 1, 1}};
  Mesh m = make_cartesian(s);
  Midpoints mids;
  std::vector<std::uint8_t> flag{1, 0, 0};
  m = split_cells(m, flag, mids);
  flag.assign(m.num_cells(), 0);
  flag[1] = 1;  // a child touching the unsplit middle cell (x = 1 face)
  m = split_cells(m, flag, mids);
  Index open = 0;
  const Interfaces ifs = build_interfaces(m, mids, true, &open);
  EXPECT_GT(open, 0);
  EXPECT_NE(test::check_mesh(m, ifs), std::vector<std::string>{});
}

// The adjacency of a conforming mesh (faces bucketed by their smallest node)
// against the global face search: the same pairs, boundary faces where the
// search leaves a face single. On the hybrid mesh (triangles and quads
// between all four cell types), refined once so that node ids interleave.
TEST(ConformingAdjacency, MatchesTheFaceSearch) {
  Mesh m = test::hybrid_mesh();
  Midpoints mids;
  m = refine_all(m, mids);
  const Adjacency a = conforming_adjacency(m);
  const FaceMatch fm = match_faces(m, true);
  ASSERT_TRUE(fm.overused.empty());
  std::vector<AdjCode> want(std::size_t(m.num_cells()) * kMaxFaces, Adjacency::kBoundary);
  for (const auto& [x, y] : fm.pairs) {
    want[std::size_t(cf_cell(x)) * kMaxFaces + cf_face(x)] = AdjCode(y);
    want[std::size_t(cf_cell(y)) * kMaxFaces + cf_face(y)] = AdjCode(x);
  }
  ASSERT_EQ(a.code.size(), want.size());
  Index pairs = 0, boundary = 0;
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(a.code[i], want[i]) << "cell " << i / kMaxFaces << " face " << i % kMaxFaces;
    pairs += want[i] >= 0;
    boundary += want[i] < 0 && int(i % kMaxFaces) < shape(m.type[i / kMaxFaces]).faces;
  }
  EXPECT_GT(pairs, 1000);
  EXPECT_GT(boundary, 100);
}

// A face shared by three cells is refused.
TEST(ConformingAdjacency, RefusesAFaceOfThreeCells) {
  Mesh m = make_cartesian({{0, 0, 0}, {2, 1, 1}, {2, 1, 1}});
  const std::vector<Index> c0(m.nodes.begin(), m.nodes.begin() + 8);
  m.add_cell(CellType::Hex, c0, 0, 3);  // a copy of cell 0: its faces are now shared by three
  EXPECT_THROW(conforming_adjacency(m), InternalError);
}
