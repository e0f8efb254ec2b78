// The native writer: a round trip through immerse's own reader, and the
// crash-safe write (no partial file, the previous file kept on failure).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/native_h5.hpp"
#include "refine/pipeline.hpp"
#include "io/mesh_input.hpp"
#include "support/fixtures.hpp"

using namespace immerse;
namespace fs = std::filesystem;

TEST(NativeH5, SummaryRoundTrip) {
  Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {3, 3, 3}});
  RefineOptions opt;
  opt.boxes.push_back({{0, 0, 0}, {0.4, 0.4, 0.4}, 1});
  const RefineResult r = refine(std::move(m), {}, opt);
  const std::string path = testing::TempDir() + "/round.h5";
  write_native_h5(path, r.mesh, r.interfaces, {"[background]\n", "test"});
  const NativeSummary s = read_native_summary(path);
  EXPECT_EQ(s.cells, r.mesh.num_cells());
  EXPECT_EQ(s.nodes, r.mesh.num_nodes());
  EXPECT_EQ(s.quad4quad, Index(r.interfaces.quad4quad.size()));
  EXPECT_EQ(s.quad4quad, 3);  // the refined corner cell has 3 inner faces
  EXPECT_EQ(s.tri4tri, 0);
  EXPECT_EQ((s.cells_by_type_level.at({5, 1})), 8);
  EXPECT_EQ((s.cells_by_type_level.at({5, 0})), 26);
  EXPECT_EQ(s.patches.size(), 6u);
  EXPECT_EQ(s.patches.at(1).first, "xmin");
  EXPECT_EQ(s.patches.at(1).second, 9 - 1 + 4);
  EXPECT_EQ(s.config_toml, "[background]\n");
}

TEST(AtomicFile, NothingAtTargetUntilCommit) {
  const std::string target = testing::TempDir() + "/atomic.bin";
  fs::remove(target);
  {
    AtomicFile f(target);
    std::ofstream(f.temp_path()) << "partial";
    EXPECT_FALSE(fs::exists(target));
  }  // no commit: the temporary is removed
  EXPECT_FALSE(fs::exists(target));
  for (const auto& e : fs::directory_iterator(testing::TempDir()))
    EXPECT_EQ(e.path().filename().string().find(".atomic.bin.tmp"), std::string::npos);
  {
    std::ofstream(target) << "previous";
    AtomicFile f(target);
    std::ofstream(f.temp_path()) << "new";
    f.commit();
  }
  std::ifstream in(target);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "new");
}

TEST(AtomicFile, MissingDirectoryIsAnOutputError) {
  EXPECT_THROW(AtomicFile("/nonexistent/dir/x.h5"), OutputError);
}
