// Gmsh MSH 4.1 output: read back with immerse's reader (through the Gmsh
// SDK) it gives the same nodes, cells, boundary faces and patches; the level
// comes back as element data; a mesh with hanging nodes is written but
// rejected as non-conforming when read (MSH cannot express hanging nodes).
#include <gmsh.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <tuple>

#include "core/error.hpp"
#include "io/mesh_input.hpp"
#include "io/writers.hpp"
#include "refine/pipeline.hpp"
#include "support/fixtures.hpp"

using namespace immerse;
namespace fs = std::filesystem;

namespace {

const NativeMeta kMeta{"", "test"};

// The hybrid mesh with every cell flagged once: all four types, level 1
// everywhere, conforming (no interfaces).
RefineResult uniform() {
  RefineOptions opt;
  opt.boxes.push_back({{-1, -1, -1}, {4, 2, 2}, 1});
  return refine(test::hybrid_mesh(), {}, opt);
}

// A box over the prism/hexahedron/tetrahedron junctions: levels 0 and 1 and
// hanging faces of both kinds.
RefineResult partial() {
  RefineOptions opt;
  opt.boxes.push_back({{0.5, 0.1, 0.1}, {2.5, 0.9, 0.9}, 1});
  return refine(test::hybrid_mesh(), {}, opt);
}

std::set<int> types_of(const Mesh& m) {
  std::set<int> s;
  for (CellType t : m.type) s.insert(int(t));
  return s;
}

std::string fresh_dir(const std::string& name) {
  const std::string dir = testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

std::vector<std::string> listing(const std::string& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(Msh, UniformlyRefinedMeshRoundTrips) {
  const RefineResult r = uniform();
  const Mesh& a = r.mesh;
  ASSERT_EQ(types_of(a), (std::set<int>{0, 1, 2, 3}));
  ASSERT_EQ(r.interfaces.tri4tri.size() + r.interfaces.quad4quad.size(), 0u);
  for (std::int8_t l : a.level) ASSERT_EQ(l, 1);

  const std::string dir = fresh_dir("msh-roundtrip");
  const std::string path = dir + "/uniform.msh";
  write_msh(path, a, r.interfaces, kMeta);
  EXPECT_EQ(listing(dir), std::vector<std::string>{"uniform.msh"}) << "no temporary left";
  const Mesh b = read_gmsh(path);

  // Nodes: same count, and every node of b is exactly one node of a (binary
  // MSH keeps the coordinates bit for bit).
  ASSERT_EQ(b.num_nodes(), a.num_nodes());
  std::map<std::array<double, 3>, Index> node_of;
  for (Index n = 0; n < a.num_nodes(); ++n) node_of[{a.point(n)[0], a.point(n)[1], a.point(n)[2]}] = n;
  ASSERT_EQ(Index(node_of.size()), a.num_nodes());
  std::vector<Index> to_a(b.num_nodes(), -1);
  std::vector<int> hit(a.num_nodes(), 0);
  for (Index n = 0; n < b.num_nodes(); ++n) {
    const auto it = node_of.find({b.point(n)[0], b.point(n)[1], b.point(n)[2]});
    ASSERT_NE(it, node_of.end()) << "node " << n << " of the file is not a node of the mesh";
    to_a[n] = it->second;
    ++hit[it->second];
  }
  for (Index n = 0; n < a.num_nodes(); ++n) ASSERT_EQ(hit[n], 1) << "node " << n;

  // Cells: the reader keeps the element tag (cell + 1) as root.
  ASSERT_EQ(b.num_cells(), a.num_cells());
  std::vector<Index> to_a_cell(b.num_cells());
  std::vector<int> seen(a.num_cells(), 0);
  for (Index c = 0; c < b.num_cells(); ++c) {
    const Index ca = b.root_tag(c) - 1;
    ASSERT_TRUE(ca >= 0 && ca < a.num_cells()) << "element tag " << b.root_tag(c);
    to_a_cell[c] = ca;
    ++seen[ca];
    ASSERT_EQ(b.type[c], a.type[ca]) << "cell " << ca;
    const auto nb = b.cell_nodes(c);
    const auto na = a.cell_nodes(ca);
    ASSERT_EQ(nb.size(), na.size());
    for (std::size_t k = 0; k < nb.size(); ++k) ASSERT_EQ(to_a[nb[k]], na[k]) << "cell " << ca << " corner " << k;
  }
  for (Index c = 0; c < a.num_cells(); ++c) ASSERT_EQ(seen[c], 1) << "cell " << c;

  // Boundary faces: same (owner, local face, tag); corner order is kept, so
  // the local face is the same one.
  using Face = std::tuple<Index, int, std::int32_t>;
  std::multiset<Face> fa, fb;
  for (std::size_t i = 0; i < a.boundary.size(); ++i)
    fa.insert({a.boundary.cell[i], a.boundary.face[i], a.boundary.tag[i]});
  for (std::size_t i = 0; i < b.boundary.size(); ++i)
    fb.insert({to_a_cell[b.boundary.cell[i]], b.boundary.face[i], b.boundary.tag[i]});
  EXPECT_EQ(fa.size(), b.boundary.size());
  EXPECT_TRUE(fa == fb);

  // Patches: same tags and names (Gmsh lists them by tag).
  std::map<std::int32_t, std::string> pa, pb;
  for (const Patch& p : a.patches) pa[p.tag] = p.name;
  for (const Patch& p : b.patches) pb[p.tag] = p.name;
  EXPECT_EQ(pa, pb);
  EXPECT_EQ(b.patches.size(), a.patches.size());
}

TEST(Msh, HangingNodesAreWrittenButRejectedWhenRead) {
  const RefineResult r = partial();
  ASSERT_GT(r.interfaces.tri4tri.size(), 0u);
  ASSERT_GT(r.interfaces.quad4quad.size(), 0u);
  const std::string path = fresh_dir("msh-hanging") + "/hanging.msh";
  write_msh(path, r.mesh, r.interfaces, kMeta);
  ASSERT_TRUE(fs::is_regular_file(path));
  try {
    read_gmsh(path);
    ADD_FAILURE() << "a mesh with hanging nodes was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("not conforming"), std::string::npos) << e.what();
  }
}

// Read through the SDK directly: the level view, the physical groups, the
// element blocks. (No read_gmsh in this test: one Gmsh session at a time.)
TEST(Msh, LevelIsElementDataAndGroupsAreNamed) {
  const RefineResult r = partial();
  const Mesh& m = r.mesh;
  ASSERT_EQ(types_of(m), (std::set<int>{0, 1, 2, 3}));
  std::set<int> levels(m.level.begin(), m.level.end());
  ASSERT_EQ(levels, (std::set<int>{0, 1}));
  const std::string path = fresh_dir("msh-level") + "/level.msh";
  write_msh(path, m, r.interfaces, kMeta);

  gmsh::initialize(0, nullptr, false);
  gmsh::option::setNumber("General.Terminal", 0);
  gmsh::open(path);

  std::vector<int> views;
  gmsh::view::getTags(views);
  ASSERT_EQ(views.size(), 1u);
  std::string name;
  gmsh::option::getString("View[0].Name", name);
  EXPECT_EQ(name, "level");
  std::string data_type;
  std::vector<std::size_t> tags;
  std::vector<double> data;
  double time = 0;
  int ncomp = 0;
  gmsh::view::getHomogeneousModelData(views[0], 0, data_type, tags, data, time, ncomp);
  EXPECT_EQ(data_type, "ElementData");
  EXPECT_EQ(ncomp, 1);
  ASSERT_EQ(tags.size(), std::size_t(m.num_cells()));
  ASSERT_EQ(data.size(), tags.size());
  std::vector<int> seen(m.num_cells(), 0);
  for (std::size_t i = 0; i < tags.size(); ++i) {
    ASSERT_TRUE(tags[i] >= 1 && tags[i] <= std::size_t(m.num_cells())) << tags[i];
    ++seen[tags[i] - 1];
    ASSERT_EQ(data[i], double(m.level[tags[i] - 1])) << "element " << tags[i];
  }
  for (int s : seen) ASSERT_EQ(s, 1);

  // Physical surfaces = the patches; one physical volume "fluid".
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups);
  std::map<std::pair<int, int>, std::string> got;
  for (const auto& [dim, tag] : groups) gmsh::model::getPhysicalName(dim, tag, got[{dim, tag}]);
  std::map<std::pair<int, int>, std::string> want;
  std::int32_t max_tag = 0;
  for (const Patch& p : m.patches) {
    want[{2, p.tag}] = p.name;
    max_tag = std::max(max_tag, p.tag);
  }
  want[{3, max_tag + 1}] = "fluid";
  EXPECT_EQ(got, want);

  // Element blocks: cells with tags 1..C by type, faces after them.
  std::vector<int> etypes;
  std::vector<std::vector<std::size_t>> etags, enodes;
  gmsh::model::mesh::getElements(etypes, etags, enodes, 3, -1);
  std::map<int, std::size_t> count3;
  for (std::size_t b = 0; b < etypes.size(); ++b) count3[etypes[b]] += etags[b].size();
  std::map<int, std::size_t> want3;
  for (CellType t : m.type) ++want3[shape(t).gmsh_type];
  EXPECT_EQ(count3, want3);
  gmsh::model::mesh::getElements(etypes, etags, enodes, 2, -1);
  std::size_t faces = 0;
  for (std::size_t b = 0; b < etypes.size(); ++b)
    for (std::size_t t : etags[b]) {
      EXPECT_GT(t, std::size_t(m.num_cells()));
      ++faces;
    }
  EXPECT_EQ(faces, m.boundary.size());
  gmsh::finalize();
}

TEST(Msh, MissingDirectoryIsAnOutputErrorAndLeavesNoFile) {
  const std::string dir = testing::TempDir() + "/msh-no-such-dir";
  fs::remove_all(dir);
  const std::string path = dir + "/x.msh";
  const Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {1, 1, 1}});
  EXPECT_THROW(write_msh(path, m, Interfaces{}, kMeta), OutputError);
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Msh, GmshErrorKeepsThePreviousFileAndNoTemporary) {
  // A corner that names no node makes the SDK fail while building the model.
  Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {1, 1, 1}});
  m.nodes[0] = m.num_nodes() + 5;
  const std::string dir = fresh_dir("msh-fail");
  const std::string path = dir + "/mesh.msh";
  std::ofstream(path) << "previous";
  try {
    write_msh(path, m, Interfaces{}, kMeta);
    ADD_FAILURE() << "no error";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("Gmsh: "), std::string::npos) << e.what();
  }
  std::ifstream in(path);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "previous");
  EXPECT_EQ(listing(dir), std::vector<std::string>{"mesh.msh"});
  fs::remove_all(dir);
}
