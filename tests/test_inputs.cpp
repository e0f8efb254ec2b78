// Background mesh input: every MSH flavour the Gmsh SDK writes reads back to
// the same mesh; the Cartesian box; rejected meshes name file and element.
#include <gmsh.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "core/error.hpp"
#include "io/mesh_input.hpp"
#include "refine/adjacency.hpp"
#include "support/fixtures.hpp"
#include "support/invariants.hpp"

using namespace immerse;
namespace fs = std::filesystem;

namespace {

// Meshes the demo's .geo once with the SDK and writes it in every MSH
// flavour (2.2 and 4.1, ASCII and binary).
std::vector<std::string> write_msh_flavours(const std::string& dir) {
  std::vector<std::string> paths;
  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(test::source_path("examples/hybrid/hybrid.geo"));
  gmsh::model::mesh::generate(3);
  for (double version : {2.2, 4.1})
    for (bool binary : {false, true}) {
      paths.push_back(dir + "/hybrid_" + std::to_string(int(version * 10)) + (binary ? "_bin" : "_ascii") + ".msh");
      gmsh::option::setNumber("Mesh.MshFileVersion", version);
      gmsh::option::setNumber("Mesh.Binary", binary ? 1 : 0);
      gmsh::write(paths.back());
    }
  gmsh::finalize();
  return paths;
}

// Formats may number nodes and elements differently: compare cells as
// (type, corner coordinates in order) and boundary faces as (tag, sorted
// corner coordinates). ASCII MSH keeps 16 digits, so coordinates are compared
// on a grid of 2^-30 (the meshes are deterministic: no flaky rounding).
using Canon = std::vector<std::vector<double>>;
double q(double x) { return double(std::llround(std::ldexp(x, 30))); }
Canon canonical_cells(const Mesh& m) {
  Canon out;
  for (Index c = 0; c < m.num_cells(); ++c) {
    std::vector<double> k{double(m.type[c])};
    for (Index n : m.cell_nodes(c))
      for (int d = 0; d < 3; ++d) k.push_back(q(m.point(n)[d]));
    out.push_back(k);
  }
  std::sort(out.begin(), out.end());
  return out;
}
Canon canonical_boundary(const Mesh& m) {
  Canon out;
  for (std::size_t i = 0; i < m.boundary.size(); ++i) {
    Index fn[4];
    const int n = face_nodes(m, m.boundary.cell[i], m.boundary.face[i], fn);
    std::vector<std::vector<double>> pts;
    for (int k = 0; k < n; ++k) pts.push_back({q(m.point(fn[k])[0]), q(m.point(fn[k])[1]), q(m.point(fn[k])[2])});
    std::sort(pts.begin(), pts.end());
    std::vector<double> key{double(m.boundary.tag[i])};
    for (const auto& p : pts) key.insert(key.end(), p.begin(), p.end());
    out.push_back(key);
  }
  std::sort(out.begin(), out.end());
  return out;
}

void expect_same(const Mesh& a, const Mesh& b, const std::string& what) {
  EXPECT_EQ(a.num_nodes(), b.num_nodes()) << what;
  EXPECT_TRUE(canonical_cells(a) == canonical_cells(b)) << what;
  EXPECT_TRUE(canonical_boundary(a) == canonical_boundary(b)) << what;
  ASSERT_EQ(a.patches.size(), b.patches.size()) << what;
  for (std::size_t i = 0; i < a.patches.size(); ++i) {
    EXPECT_EQ(a.patches[i].tag, b.patches[i].tag) << what;
    EXPECT_EQ(a.patches[i].name, b.patches[i].name) << what;
  }
}

}  // namespace

TEST(GmshInput, AllMshFlavoursGiveTheSameMesh) {
  const std::string dir = testing::TempDir() + "/immerse_msh";
  fs::create_directories(dir);
  const std::vector<std::string> paths = write_msh_flavours(dir);
  const Mesh first = read_gmsh(paths[0]);
  std::set<CellType> types(first.type.begin(), first.type.end());
  EXPECT_EQ(types.size(), 4u);
  EXPECT_EQ(first.patches.size(), 5u);
  for (std::size_t i = 1; i < paths.size(); ++i) expect_same(first, read_gmsh(paths[i]), paths[i]);
}

TEST(GmshInput, HybridMeshHasEveryTypeAndNamedPatches) {
  const Mesh m = test::hybrid_mesh();
  std::set<CellType> types(m.type.begin(), m.type.end());
  EXPECT_EQ(types.size(), 4u);
  std::map<std::string, int> tag;
  for (const Patch& p : m.patches) tag[p.name] = p.tag;
  EXPECT_EQ(tag, (std::map<std::string, int>{{"inlet", 1}, {"outlet", 2}, {"walls", 3}, {"bottom", 4}, {"top", 5}}));
  // Each cell is its own root, and its element tag is kept, once per cell.
  ASSERT_EQ(m.input_tag.size(), std::size_t(m.num_cells()));
  for (Index c = 0; c < m.num_cells(); ++c) ASSERT_EQ(m.root[c], c);
  EXPECT_GT(*std::min_element(m.input_tag.begin(), m.input_tag.end()), 0);
  EXPECT_EQ(std::set<Index>(m.input_tag.begin(), m.input_tag.end()).size(), m.input_tag.size());
  EXPECT_EQ(test::check_mesh(m, {}), std::vector<std::string>{});
}

TEST(GmshInput, RejectionsNameFileAndElement) {
  const std::string bad = test::source_path("tests/bad/");
  const std::vector<std::pair<std::string, std::string>> cases{
      {"inverted_tet.msh", "element 2 (TETRA4) is inverted"},
      {"flat_pyramid.msh", "element 1 (PYRA5) is inverted or flat"},  // volume 3e-15 > 0, yet flat
      {"tangled_tets.msh", "overlap: they lie on the same side of the face they share"},
      {"second_order_tet.msh", "element 7: unsupported Tetrahedron 10"},
      {"not_a_face.msh", "boundary element 42 (TRI3)"},
      {"hanging_nodes.msh", "not conforming"},
      {"unglued_blocks.msh", "not conforming"},
  };
  for (const auto& [file, phrase] : cases) {
    try {
      read_gmsh(bad + file);
      ADD_FAILURE() << file << " was accepted";
    } catch (const InputError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(file), std::string::npos) << msg;
      EXPECT_NE(msg.find(phrase), std::string::npos) << msg;
    }
  }
}

TEST(CartesianInput, BoxWithSixPatches) {
  const Mesh m = make_cartesian({{-1, 0, 0}, {1, 2, 3}, {2, 3, 4}});
  EXPECT_EQ(m.num_cells(), 24);
  EXPECT_EQ(m.num_nodes(), 3 * 4 * 5);
  const auto area = test::boundary_area_by_tag(m);
  // xmin, xmax: 2*3; ymin, ymax: 2*3; zmin, zmax: 2*2.
  const std::vector<std::pair<int, double>> want{{1, 6}, {2, 6}, {3, 6}, {4, 6}, {5, 4}, {6, 4}};
  ASSERT_EQ(area.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(area[i].first, want[i].first);
    EXPECT_NEAR(area[i].second, want[i].second, 1e-12);
  }
  EXPECT_NEAR(test::total_volume(m), 2 * 2 * 3, 1e-12);
  EXPECT_EQ(test::check_mesh(m, {}), std::vector<std::string>{});
  EXPECT_THROW(make_cartesian({{0, 0, 0}, {1, 1, 1}, {0, 1, 1}}), InputError);
  EXPECT_THROW(make_cartesian({{0, 0, 0}, {0, 1, 1}, {1, 1, 1}}), InputError);
}

// The grid's adjacency is the one the face search finds, code for code
// (every neighbour and its face, every boundary face), on boxes one cell
// thick along each axis in turn and on one with none.
TEST(CartesianInput, TheGridsAdjacencyIsTheSearchedOne) {
  for (const std::array<Index, 3> cells : {std::array<Index, 3>{1, 1, 1}, {3, 2, 4}, {1, 5, 2}, {6, 1, 3}, {2, 3, 1}}) {
    const CartesianSpec spec{{-1, 0, 0.5}, {1, 2, 3}, cells};
    const Adjacency want = conforming_adjacency(make_cartesian(spec));
    const Adjacency got = cartesian_adjacency(spec);
    ASSERT_EQ(got.code.size(), want.code.size());
    Index boundary = 0;
    for (std::size_t i = 0; i < want.code.size(); ++i) {
      EXPECT_EQ(got.code[i], want.code[i]) << "cells " << cells[0] << "x" << cells[1] << "x" << cells[2] << ", cell "
                                           << i / kMaxFaces << " face " << i % kMaxFaces;
      boundary += want.code[i] == Adjacency::kBoundary;
    }
    EXPECT_EQ(boundary, 2 * (cells[0] * cells[1] + cells[1] * cells[2] + cells[0] * cells[2]));
  }
}
