// The native writer: a round trip through immerse's own reader, and the
// crash-safe write (no partial file, the previous file kept on failure).
#include <gtest/gtest.h>

#include <hdf5.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <future>
#include <map>
#include <stdexcept>
#include <thread>

#include "core/error.hpp"
#include "geometry/body_index.hpp"
#include "geometry/mask.hpp"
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

namespace {

// Every dataset of an HDF5 file by path, as raw bytes with its type's size
// and shape: two files that hold the same data compare equal, whatever the
// order their objects were written in.
std::map<std::string, std::string> datasets(const std::string& path) {
  std::map<std::string, std::string> out;
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  EXPECT_GE(f, 0) << path;
  // Links, not objects: a dataset that VTKHDF links to is listed under both names.
  auto visit = [](hid_t obj, const char* name, const H5L_info_t*, void* data) -> herr_t {
    H5O_info_t info;
    if (H5Oget_info_by_name2(obj, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0 || info.type != H5O_TYPE_DATASET)
      return 0;
    const hid_t d = H5Dopen2(obj, name, H5P_DEFAULT);
    const hid_t t = H5Dget_type(d), sp = H5Dget_space(d);
    const hssize_t n = H5Sget_simple_extent_npoints(sp);
    std::string bytes(std::size_t(n) * H5Tget_size(t), '\0');
    H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, bytes.data());
    hsize_t dims[8] = {};
    const int rank = H5Sget_simple_extent_dims(sp, dims, nullptr);
    std::string key = std::to_string(H5Tget_class(t)) + ":" + std::to_string(H5Tget_size(t));
    for (int r = 0; r < rank; ++r) key += "x" + std::to_string(dims[r]);
    (*static_cast<std::map<std::string, std::string>*>(data))[name] = key + "|" + bytes;
    H5Sclose(sp);
    H5Tclose(t);
    H5Dclose(d);
    return 0;
  };
  H5Lvisit(f, H5_INDEX_NAME, H5_ITER_INC, visit, &out);
  H5Fclose(f);
  return out;
}

struct MaskedCase {
  Surface sphere = test::sphere_surface(2.0, 0.5, 0.5, 0.3, 3);
  BodyIndex index{sphere};
  RefineResult r = refine(test::hybrid_mesh(), std::vector<BodyTarget>{{"s", &index, 2}}, {});
  Mask mask = compute_mask(r.mesh, r.interfaces, std::vector<BodyQueries>{{&index, nullptr, true}}, {});
};

}  // namespace

// The command writes the native file's mesh while the mask is computed and
// asks for the mask afterwards: the file holds the same datasets, byte for
// byte, as one written with the mask at hand, and the mesh is out before
// the mask is asked for.
TEST(NativeH5, MaskLaterGivesTheSameFile) {
  const MaskedCase k;
  const std::string now = testing::TempDir() + "/mask_now.h5", later = testing::TempDir() + "/mask_later.h5";
  fs::remove(later);
  write_native_h5(now, k.r.mesh, k.r.interfaces, {"", "test"}, &k.mask);
  std::promise<const Mask*> ready;
  std::shared_future<const Mask*> future = ready.get_future().share();
  bool mesh_out = false, asked = false;
  std::thread writer([&] {
    write_native_h5(later, k.r.mesh, k.r.interfaces, {"", "test"}, [&] {
      asked = true;
      return future.get();
    }, [&] { mesh_out = !asked; });
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));  // the writer waits
  EXPECT_FALSE(fs::exists(later));
  ready.set_value(&k.mask);
  writer.join();
  EXPECT_TRUE(mesh_out);
  const auto a = datasets(now), b = datasets(later);
  EXPECT_GT(a.size(), 20u);
  EXPECT_TRUE(a.count("cells/distance") && a.count("VTKHDF/PointData/inside"));
  EXPECT_EQ(a, b);
}

// A mask that fails leaves no file, and no temporary beside it.
TEST(NativeH5, MaskThatFailsLeavesNoFile) {
  const MaskedCase k;
  const fs::path dir = fs::path(testing::TempDir()) / "mask_fails";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = (dir / "out.h5").string();
  EXPECT_THROW(write_native_h5(path, k.r.mesh, k.r.interfaces, {"", "test"},
                               []() -> const Mask* { throw std::runtime_error("no mask"); }),
               OutputError);
  EXPECT_TRUE(fs::is_empty(dir));
}

// The VTKHDF connectivity, written in slabs when prisms reorder it: every
// cell's corners in VTK's order, across the slabs' seams (more than one
// slab of 2^18 entries).
TEST(NativeH5, VtkConnectivityAcrossSlabs) {
  RefineOptions opt;
  opt.boxes.push_back({{-100, -100, -100}, {100, 100, 100}, 2});
  const RefineResult r = refine(test::hybrid_mesh(), {}, opt);
  const Mesh& m = r.mesh;
  ASSERT_GT(m.nodes.size(), std::size_t(3) << 18);
  Index prisms = 0;
  for (Index c = 0; c < m.num_cells(); ++c) prisms += m.type[c] == CellType::Prism;
  ASSERT_GT(prisms, 1000);
  const std::string path = testing::TempDir() + "/vtk_slabs.h5";
  write_native_h5(path, m, r.interfaces, {"", "test"});
  const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hid_t d = H5Dopen2(f, "VTKHDF/Connectivity", H5P_DEFAULT);
  ASSERT_GE(d, 0);
  std::vector<std::int64_t> conn(m.nodes.size());
  const hid_t sp = H5Dget_space(d);
  EXPECT_EQ(H5Sget_simple_extent_npoints(sp), hssize_t(conn.size()));
  EXPECT_GE(H5Dread(d, H5T_NATIVE_INT64, H5S_ALL, H5S_ALL, H5P_DEFAULT, conn.data()), 0);
  H5Sclose(sp);
  H5Dclose(d);
  H5Fclose(f);
  Index wrong = 0;
  for (Index c = 0; c < m.num_cells(); ++c) {
    const ShapeDef& s = shape(m.type[c]);
    for (int k = 0; k < s.corners; ++k)
      wrong += conn[m.offsets[c] + k] != m.nodes[m.offsets[c] + s.vtk_order[k]];
  }
  EXPECT_EQ(wrong, 0);
}
