// The split tables against the paper itself: the child lists, new-node
// definitions and interface conventions are parsed from the paper's LaTeX
// source and NOTES.md (shared/paper) and compared with split_tables.hpp.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "mesh/measures.hpp"
#include "refine/split.hpp"
#include "refine/split_faces.hpp"
#include "refine/split_tables.hpp"
#include "support/fixtures.hpp"

using namespace immerse;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream f(path);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string paper() { return slurp(test::shared_path("paper/000_25dfa3139fa1dc20.txt")); }

std::vector<int> numbers(const std::string& s) {
  std::vector<int> out;
  static const std::regex n(R"(n_\{(\d+)\})");
  for (auto it = std::sregex_iterator(s.begin(), s.end(), n); it != std::sregex_iterator(); ++it)
    out.push_back(std::stoi((*it)[1]));
  return out;
}

// The paper's children of one parent: (type name, node list) in order.
std::vector<std::pair<std::string, std::vector<int>>> paper_children(const std::string& intro) {
  const std::string p = paper();
  const auto start = p.find(intro);
  EXPECT_NE(start, std::string::npos) << intro;
  const auto end = p.find("\\end{align*}", start);
  const std::string block = p.substr(start, end - start);
  std::vector<std::pair<std::string, std::vector<int>>> out;
  static const std::regex row(R"(E\^\{(\d+)\}_\{\\mathrm\{(\w+)\}\}\s*&=\s*\\\{([^}]*\}[^\\]*)\\\})");
  for (auto it = std::sregex_iterator(block.begin(), block.end(), row); it != std::sregex_iterator(); ++it) {
    EXPECT_EQ(std::stoi((*it)[1]), int(out.size()) + 1);
    out.push_back({(*it)[2], numbers((*it)[3])});
  }
  return out;
}

const char* kIntro[4] = {"A tetrahedron is divided into", "A pyramid is divided into",
                         "A prism is divided into", "A hexahedron is divided into"};

}  // namespace

TEST(SplitTables, PaperIsAvailable) {
  ASSERT_FALSE(paper().empty()) << "paper not found at " << test::shared_path("paper");
}

TEST(SplitTables, ChildListsEqualThePaper) {
  for (int t = 0; t < kNumCellTypes; ++t) {
    const auto want = paper_children(kIntro[t]);
    const SplitDef& d = kSplits[t];
    ASSERT_EQ(int(want.size()), d.children) << kShapes[t].name;
    for (int c = 0; c < d.children; ++c) {
      const ShapeDef& cs = shape(d.child[c].type);
      EXPECT_EQ(want[c].first, cs.name) << kShapes[t].name << " child " << c + 1;
      std::vector<int> got(d.child[c].n.begin(), d.child[c].n.begin() + cs.corners);
      EXPECT_EQ(want[c].second, got) << kShapes[t].name << " child " << c + 1;
    }
  }
}

TEST(SplitTables, NewNodesEqualTheNotes) {
  // NOTES.md: "| TETRA4 (CGNS TETRA_10) | n1..n4 | n5=(1,2) n6=(2,3) ... |"
  const std::string notes = slurp(test::shared_path("paper/NOTES.md"));
  ASSERT_FALSE(notes.empty());
  for (int t = 0; t < kNumCellTypes; ++t) {
    const std::string name(kShapes[t].name);
    const auto row = notes.find("| " + name + " (CGNS");
    ASSERT_NE(row, std::string::npos) << name;
    const std::string line = notes.substr(row, notes.find('\n', row) - row);
    static const std::regex def(R"(n(\d+)=(centre of all 8|[^()]*\(([\d,]+)\)))");
    const SplitDef& d = kSplits[t];
    int seen = 0;
    for (auto it = std::sregex_iterator(line.begin(), line.end(), def); it != std::sregex_iterator(); ++it) {
      const int local = std::stoi((*it)[1]);
      const int k = local - kShapes[t].corners - 1;
      ASSERT_GE(k, 0);
      ASSERT_LT(k, d.new_nodes);
      const NewNodeDef& nd = d.made[k];
      ++seen;
      if ((*it)[2] == "centre of all 8") {
        EXPECT_EQ(nd.kind, NewNodeKind::Centre) << name << " n" << local;
        continue;
      }
      std::vector<int> want;
      std::stringstream ss((*it)[3]);
      for (std::string x; std::getline(ss, x, ',');) want.push_back(std::stoi(x));
      const int n = nd.kind == NewNodeKind::Edge ? 2 : nd.kind == NewNodeKind::Face ? 4 : 8;
      EXPECT_EQ(int(want.size()), n) << name << " n" << local;
      std::vector<int> got(nd.from.begin(), nd.from.begin() + n);
      // Edges are unordered pairs; face centres are sets of corners.
      std::sort(want.begin(), want.end());
      std::sort(got.begin(), got.end());
      EXPECT_EQ(want, got) << name << " n" << local;
    }
    EXPECT_EQ(seen, d.new_nodes) << name;
  }
}

TEST(SplitTables, InterfaceConventionsEqualThePaper) {
  const std::string p = paper();
  auto child = [&](const std::string& name) {
    const auto at = p.find(name + "=\\{");
    EXPECT_NE(at, std::string::npos) << name;
    return numbers(p.substr(at, p.find("\\}", at) - at));
  };
  for (int s = 0; s < 4; ++s) {
    const auto tri = child("T_{" + std::to_string(s + 1) + "}");
    EXPECT_EQ(tri, std::vector<int>(kTriSlaves[s].begin(), kTriSlaves[s].end()));
    const auto quad = child("Q_{" + std::to_string(s + 1) + "}");
    EXPECT_EQ(quad, std::vector<int>(kQuadSlaves[s].begin(), kQuadSlaves[s].end()));
  }
  // Hanging node formulas: n_k = 1/2 (n_a + n_b).
  for (int k = 0; k < 3; ++k) {
    const std::string f = "n_{" + std::to_string(4 + k) + "} &= \\frac{1}{2}\\left(n_{" +
                          std::to_string(kTriHanging[k][0]) + "}+n_{" + std::to_string(kTriHanging[k][1]) + "}";
    EXPECT_NE(p.find(f), std::string::npos) << f;
  }
  for (int k = 0; k < 4; ++k) {
    const std::string f = "n_{" + std::to_string(5 + k) + "} &= \\frac{1}{2}\\left(n_{" +
                          std::to_string(kQuadHanging[k][0]) + "}+n_{" + std::to_string(kQuadHanging[k][1]) + "}";
    EXPECT_NE(p.find(f), std::string::npos) << f;
  }
}

TEST(Shapes, FacesAreOutwardAndCellsClosed) {
  for (int t = 0; t < kNumCellTypes; ++t) {
    const Mesh m = test::reference_cell(CellType(t));
    const Vec3 c = cell_centroid(m, 0);
    Vec3 sum{0, 0, 0};
    for (int f = 0; f < kShapes[t].faces; ++f) {
      Index fn[4];
      const int n = face_nodes(m, 0, f, fn);
      const Vec3 a = face_area_vector(m, fn, n);
      Vec3 fc{0, 0, 0};
      for (int k = 0; k < n; ++k)
        for (int d = 0; d < 3; ++d) fc[d] += m.point(fn[k])[d] / n;
      double dot = 0;
      for (int d = 0; d < 3; ++d) {
        dot += a[d] * (fc[d] - c[d]);
        sum[d] += a[d];
      }
      EXPECT_GT(dot, 0) << kShapes[t].name << " face " << f << " points inward";
    }
    for (double s : sum) EXPECT_NEAR(s, 0, 1e-14) << kShapes[t].name;
    EXPECT_GT(cell_volume(m, 0), 0);
  }
}

// cell_volume takes its cones from corner 0 (the cones it is on vanish);
// the divergence theorem's sum is the same from any point. Checked against
// the same sum from the centroid, every cone kept, on distorted cells of
// every shape (faces warped: a quad's two splits differ), and a hexahedron
// against the integral of its trilinear map's Jacobian (Gauss, 2 points a
// direction: exact for its degree).
TEST(Shapes, VolumeFromCornerZeroIsTheDivergenceSumFromAnyPoint) {
  auto cone6 = [](const Vec3& a, const Vec3& b, const Vec3& c) {
    return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
  };
  for (int t = 0; t < kNumCellTypes; ++t)
    for (unsigned seed = 1; seed < 40; ++seed) {
      Mesh m = test::reference_cell(CellType(t));
      test::distort_all(m, 0.3, seed);
      const Vec3 o = cell_centroid(m, 0);
      double v6 = 0;
      for (int f = 0; f < kShapes[t].faces; ++f) {
        Index fn[4];
        const int n = face_nodes(m, 0, f, fn);
        Vec3 p[4];
        for (int k = 0; k < n; ++k)
          for (int d = 0; d < 3; ++d) p[k][d] = m.point(fn[k])[d] - o[d];
        v6 += n == 3 ? cone6(p[0], p[1], p[2])
                     : 0.5 * (cone6(p[0], p[1], p[2]) + cone6(p[0], p[2], p[3]) + cone6(p[0], p[1], p[3]) +
                              cone6(p[1], p[2], p[3]));
      }
      EXPECT_NEAR(cell_volume(m, 0), v6 / 6, 1e-13 * std::fabs(v6)) << kShapes[t].name << " seed " << seed;
      if (CellType(t) != CellType::Hex) continue;
      // x(r,s,u) = sum of the corners' trilinear weights; corner k at (k&1 ^ k>>1&1, k>>1&1, k>>2) in [0,1]^3.
      double vol = 0;
      const double g[2] = {0.5 - 0.5 / std::sqrt(3.0), 0.5 + 0.5 / std::sqrt(3.0)};
      for (double r : g)
        for (double s : g)
          for (double u : g) {
            double jac[3][3] = {};
            for (int k = 0; k < 8; ++k) {
              const int a = (k & 1) ^ ((k >> 1) & 1), b = (k >> 1) & 1, c = k >> 2;
              const double wr = a ? r : 1 - r, ws = b ? s : 1 - s, wu = c ? u : 1 - u;
              const double dr = (a ? 1 : -1) * ws * wu, ds = wr * (b ? 1 : -1) * wu, du = wr * ws * (c ? 1 : -1);
              for (int d = 0; d < 3; ++d) {
                jac[d][0] += m.point(Index(k))[d] * dr;
                jac[d][1] += m.point(Index(k))[d] * ds;
                jac[d][2] += m.point(Index(k))[d] * du;
              }
            }
            vol += 0.125 * (jac[0][0] * (jac[1][1] * jac[2][2] - jac[1][2] * jac[2][1]) -
                            jac[0][1] * (jac[1][0] * jac[2][2] - jac[1][2] * jac[2][0]) +
                            jac[0][2] * (jac[1][0] * jac[2][1] - jac[1][1] * jac[2][0]));
          }
      EXPECT_NEAR(cell_volume(m, 0), vol, 1e-13 * std::fabs(vol)) << "hexahedron seed " << seed;
    }
}

TEST(Shapes, FormatOrdersArePermutations) {
  std::set<int> gmsh, vtk;
  for (const ShapeDef& s : kShapes) {
    gmsh.insert(s.gmsh_type);
    vtk.insert(s.vtk_type);
    std::set<int> p(s.vtk_order.begin(), s.vtk_order.begin() + s.corners);
    EXPECT_EQ(int(p.size()), s.corners);
    EXPECT_EQ(*p.begin(), 0);
    EXPECT_EQ(*p.rbegin(), s.corners - 1);
  }
  EXPECT_EQ(gmsh, (std::set<int>{4, 5, 6, 7}));
  EXPECT_EQ(vtk, (std::set<int>{10, 12, 13, 14}));
  // VTK's wedge is mirrored: [0,2,1,3,5,4].
  const auto& w = shape(CellType::Prism).vtk_order;
  EXPECT_EQ(std::vector<int>(w.begin(), w.begin() + 6), (std::vector<int>{0, 2, 1, 3, 5, 4}));
}

// Children of affine and randomly distorted cells: all positive, summing to
// the parent, with the reference volume ratios of NOTES.md when affine.
class ChildVolumes : public ::testing::TestWithParam<int> {};

TEST_P(ChildVolumes, PositiveAndConserved) {
  const CellType t = CellType(GetParam());
  for (unsigned seed = 0; seed < 25; ++seed) {
    Mesh m = test::reference_cell(t);
    if (seed > 0) test::distort_all(m, 0.25, seed);
    const double parent = cell_volume(m, 0);
    Midpoints mids;
    std::vector<std::uint8_t> flag{1};
    const Mesh r = split_cells(m, flag, mids);
    ASSERT_EQ(r.num_cells(), split_def(t).children);
    double sum = 0;
    for (Index c = 0; c < r.num_cells(); ++c) {
      const double v = cell_volume(r, c);
      EXPECT_GT(v, 0) << shape(t).name << " seed " << seed << " child " << c + 1;
      sum += v;
      if (seed == 0) {
        // Affine: 1/8 each, except the pyramid's tetrahedra (1/16).
        const double want = r.type[c] == CellType::Tet && t == CellType::Pyramid ? parent / 16 : parent / 8;
        EXPECT_NEAR(v, want, 1e-14) << shape(t).name << " child " << c + 1;
      }
    }
    EXPECT_NEAR(sum, parent, 1e-13 * parent) << shape(t).name << " seed " << seed;
  }
}

// Boundary faces go to the child faces that tile them, and every child face
// not on the parent's boundary is shared by exactly two children.
TEST_P(ChildVolumes, ChildFacesTileParentFaces) {
  const CellType t = CellType(GetParam());
  Mesh m = test::reference_cell(t);
  test::distort_all(m, 0.2, 7);
  Midpoints mids;
  std::vector<std::uint8_t> flag{1};
  const Mesh r = split_cells(m, flag, mids);
  for (int f = 0; f < shape(t).faces; ++f) {
    Index fn[4];
    const int n = face_nodes(m, 0, f, fn);
    const Vec3 want = face_area_vector(m, fn, n);
    Vec3 got{0, 0, 0};
    int pieces = 0;
    for (std::size_t i = 0; i < r.boundary.size(); ++i) {
      if (r.boundary.tag[i] != f + 1) continue;
      Index cn[4];
      const int k = face_nodes(r, r.boundary.cell[i], r.boundary.face[i], cn);
      EXPECT_EQ(k, n);
      const Vec3 a = face_area_vector(r, cn, k);
      for (int d = 0; d < 3; ++d) got[d] += a[d];
      ++pieces;
    }
    EXPECT_EQ(pieces, 4) << shape(t).name << " face " << f;
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(got[d], want[d], 1e-14) << shape(t).name << " face " << f;
  }
  // Interior child faces pair up (by sorted node ids).
  std::map<std::vector<Index>, int> seen;
  for (Index c = 0; c < r.num_cells(); ++c)
    for (int f = 0; f < shape(r.type[c]).faces; ++f) {
      if (kChildFaceParent[int(t)][c][f] >= 0) continue;
      Index fn[4];
      const int n = face_nodes(r, c, f, fn);
      std::vector<Index> k(fn, fn + n);
      std::sort(k.begin(), k.end());
      ++seen[k];
    }
  for (const auto& [k, n] : seen) EXPECT_EQ(n, 2) << shape(t).name;
}

INSTANTIATE_TEST_SUITE_P(AllShapes, ChildVolumes, ::testing::Range(0, kNumCellTypes),
                         [](const auto& info) { return std::string(kShapes[info.param].name); });
