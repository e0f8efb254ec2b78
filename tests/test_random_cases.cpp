// Randomized invariant testing: random hybrid backgrounds from Gmsh, random
// distortion, boxes and bodies; every invariant checked on each output
// (support/case_check.hpp). A failing case is shrunk and printed as one line
// to keep in tests/regressions/random_cases.txt. docs/testing.md has the
// long mode (IMMERSE_RANDOM_CASES, IMMERSE_RANDOM_SEED) and IMMERSE_RANDOM_CASE.
#include <gtest/gtest.h>

#include <chrono>
#include <cstdlib>
#include <fstream>

#include "mesh/measures.hpp"
#include "support/case_check.hpp"
#include "support/fixtures.hpp"
#include "support/invariants.hpp"

using namespace immerse;
using namespace immerse::test;

namespace {

long env_number(const char* name, long fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtol(v, nullptr, 10) : fallback;
}

std::string report(const RandomCase& c, const CaseOutcome& o) {
  std::string s;
  for (const std::string& v : o.violations) s += "  " + v + "\n";
  return s + "reproduce: IMMERSE_RANDOM_CASE='" + to_string(c) + "' " + "test_random_cases --gtest_filter=RandomCases.One\n";
}

// Fails the test with `o`'s violations and, if asked, a shrunk reproducer.
void report_failure(const RandomCase& c, const CaseOutcome& o, bool shrink_it) {
  std::string msg = "case fails:\n" + report(c, o);
  if (shrink_it) {
    const RandomCase small = shrink(c, [](const RandomCase& s) { return !try_case(s).violations.empty(); });
    msg += "shrunk:\n" + report(small, try_case(small));
  }
  ADD_FAILURE() << msg;
}

}  // namespace

TEST(RandomCases, BackgroundsHaveAllFourTypesAndEveryPatch) {
  // Each order of the blocks, both file versions, binary and ASCII.
  for (int order = 0; order < 6; ++order) {
    MeshSpec s;
    s.order = order;
    s.version = order % 2 ? 41 : 22;
    s.binary = order / 3;
    TempDir dir;
    const Mesh m = make_hybrid_mesh(s, dir.path);
    int types[4] = {0, 0, 0, 0};
    for (CellType t : m.type) ++types[int(t)];
    for (int t = 0; t < 4; ++t) EXPECT_GT(types[t], 0) << "order " << order << " type " << t;
    const auto area = boundary_area_by_tag(m);
    ASSERT_EQ(area.size(), 6u);
    const double want[6] = {1, 1, 3, 3, 3, 3};  // the 3 x 1 x 1 box's faces
    for (int k = 0; k < 6; ++k) {
      EXPECT_EQ(area[k].first, k + 1);
      EXPECT_NEAR(area[k].second, want[k], 1e-12);
    }
    EXPECT_NEAR(total_volume(m), 3, 1e-12);
    EXPECT_TRUE(jacobians_positive(m));
  }
  // A hexahedron with a positive volume and a corner pushed past its
  // neighbours: jacobians_positive() must see it.
  Mesh hex = reference_cell(CellType::Hex);
  for (int d = 0; d < 3; ++d) hex.xyz[3 * 6 + d] = 0.4;
  EXPECT_GT(cell_volume(hex, 0), 0);
  EXPECT_FALSE(jacobians_positive(hex));
}

TEST(RandomCases, CasesPrintAndParseBack) {
  for (unsigned seed = 1; seed < 200; ++seed) {
    const RandomCase c = random_case(seed);
    ASSERT_EQ(to_string(parse_case(to_string(c))), to_string(c));
  }
  EXPECT_THROW(parse_case("size=1,2"), std::invalid_argument);
  EXPECT_THROW(parse_case("wing=1"), std::invalid_argument);
}

TEST(RandomCases, ShrinkingFindsASmallFailingCase) {
  // A predicate in place of a real failure: "fails" while a torus at level
  // 2 or more is present.
  RandomCase c;
  for (unsigned seed = 1; c.bodies.size() < 3 || c.boxes.empty() || c.distort == 0; ++seed) c = random_case(seed);
  c.bodies[1].kind = BodyKind::Torus;
  c.bodies[1].level = 3;
  auto fails = [](const RandomCase& s) {
    for (const BodySpec& b : s.bodies)
      if (b.kind == BodyKind::Torus && b.level >= 2) return true;
    return false;
  };
  const RandomCase s = shrink(c, fails);
  ASSERT_EQ(s.bodies.size(), 1u);
  EXPECT_EQ(s.bodies[0].level, 2);
  EXPECT_TRUE(s.boxes.empty());
  EXPECT_EQ(s.distort, 0);
  EXPECT_EQ(s.mesh.nz, 1);
  EXPECT_TRUE(simpler_cases(s).size() > 0);
}

TEST(RandomCases, ChecksCatchBrokenOutputs) {
  // The checks must fail when the output is wrong: one case, broken in
  // several ways after the fact.
  RandomCase c = parse_case(
      "seed=0 size=2,1,1 cuts=0.6,1.3 gmsh=3,3,3,3,6,7,41,0 h=0.35 distort=0.2,5 "
      "box=0.2,0.2,0.2,0.9,0.8,0.8,1 sphere=1.4,0.5,0.5,1,0,0,0,0.25,0,0,2,2");
  TempDir dir;
  CaseRun r = run_case(c, dir.path);
  ASSERT_EQ(check_case(c, r), std::vector<std::string>{});
  // Breaks a copy of the output; true when a message names what broke.
  auto caught = [&](const std::string& what, auto change) {
    const RefineResult result = r.result;
    const Mask mask = r.mask;
    change(r);
    const std::vector<std::string> v = check_case(c, r);
    r.result = result;
    r.mask = mask;
    for (const std::string& s : v)
      if (s.find(what) != std::string::npos) return true;
    for (const std::string& s : v) std::printf("  (other) %s\n", s.c_str());
    return false;
  };
  // An interface row lost: its faces are open.
  EXPECT_TRUE(caught("open", [](CaseRun& r) {
    auto& t = r.result.interfaces.quad4quad.size() ? r.result.interfaces.quad4quad : r.result.interfaces.tri4tri;
    t.resize(t.size() - 1);
  }));
  // Two slaves of an interface swapped: not the paper's order.
  EXPECT_TRUE(caught("convention's child face", [](CaseRun& r) {
    auto& s = r.result.interfaces.tri4tri.slaves;
    std::swap(s[0], s[1]);
  }));
  // A cell next to an interface one level finer: balance broken.
  EXPECT_TRUE(caught("slave level", [](CaseRun& r) { ++r.result.mesh.level[r.result.interfaces.tri4tri.slave_cell(0, 0)]; }));
  // A crossed cell left a level short.
  EXPECT_TRUE(caught("crosses cell", [](CaseRun& r) {
    Mesh& m = r.result.mesh;
    for (Index k = 0; k < m.num_cells(); ++k)
      if (m.level[k] == 2 && r.indices[0]->crosses(m, k, Criterion::Exact)) {
        m.level[k] = 1;
        break;
      }
  }));
  // A hanging node moved off its edge.
  EXPECT_TRUE(caught("hanging node", [](CaseRun& r) { r.result.mesh.xyz[3 * r.result.interfaces.tri4tri.nodes[3]] += 1e-3; }));
  // A corner on the boundary moved: volumes and boundary areas change.
  EXPECT_TRUE(caught("boundary area", [](CaseRun& r) {
    Index fn[4];
    face_nodes(r.result.mesh, r.result.mesh.boundary.cell[0], r.result.mesh.boundary.face[0], fn);
    for (int d = 0; d < 3; ++d) r.result.mesh.xyz[3 * fn[0] + d] += 1e-3;
  }));
  // A far cell's mask flipped.
  EXPECT_TRUE(caught("analytically", [](CaseRun& r) {
    const Mesh& m = r.result.mesh;
    for (Index k = 0; k < m.num_cells(); ++k)
      if (cell_centroid(m, k)[0] < 0.3) {
        r.mask.cell_inside[k] = 1;
        r.mask.cell_body[k] = 0;
        r.mask.cell_distance[k] = -r.mask.cell_distance[k];
        break;
      }
  }));
}

// The quick set in CI; IMMERSE_RANDOM_CASES=1000 for the long mode.
TEST(RandomCases, RandomSet) {
  const long n = env_number("IMMERSE_RANDOM_CASES", 50);
  const long seed = env_number("IMMERSE_RANDOM_SEED", 1);
  const bool verbose = env_number("IMMERSE_RANDOM_VERBOSE", 0) != 0;
  const auto t0 = std::chrono::steady_clock::now();
  Index cells = 0;
  int failed = 0;
  for (long i = 0; i < n; ++i) {
    const RandomCase c = random_case(unsigned(seed + i));
    const CaseOutcome o = try_case(c);
    cells += o.cells_out;
    if (verbose)
      std::printf("%s: %lld -> %lld cells, %.2f s%s\n", to_string(c).c_str(), static_cast<long long>(o.cells_in),
                  static_cast<long long>(o.cells_out), o.seconds, o.violations.empty() ? "" : ", FAILED");
    if (o.violations.empty()) continue;
    ++failed;
    report_failure(c, o, true);
  }
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::printf("%ld random cases from seed %ld: %d failed, %lld cells in all, %.1f s\n", n, seed, failed,
              static_cast<long long>(cells), t);
}

// The shrunk reproducers of failures found so far, kept as regressions.
TEST(RandomCases, KeptRegressions) {
  std::ifstream in(source_path("tests/regressions/random_cases.txt"));
  ASSERT_TRUE(in) << "tests/regressions/random_cases.txt";
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    ++n;
    SCOPED_TRACE(line);
    const RandomCase c = parse_case(line);
    const CaseOutcome o = try_case(c);
    if (!o.violations.empty()) report_failure(c, o, false);
  }
  EXPECT_GT(n, 0);
}

// IMMERSE_RANDOM_CASE='...': one case, as the reproducer line prints it.
TEST(RandomCases, One) {
  const char* line = std::getenv("IMMERSE_RANDOM_CASE");
  if (!line) GTEST_SKIP() << "set IMMERSE_RANDOM_CASE to a case line";
  const RandomCase c = parse_case(line);
  const CaseOutcome o = try_case(c);
  std::printf("%lld cells in, %lld out, %.2f s\n", static_cast<long long>(o.cells_in), static_cast<long long>(o.cells_out), o.seconds);
  EXPECT_EQ(o.violations, std::vector<std::string>{});
}
