// STL input: ASCII and binary read the same triangles, binary is known by its
// size (even with "solid" in its header), degenerate triangles are counted.
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>

#include "core/error.hpp"
#include "geometry/surface.hpp"
#include "support/fixtures.hpp"

using namespace immerse;

namespace {

const float kTris[3][9] = {{0, 0, 0, 1, 0, 0, 0, 1, 0},
                           {0, 0, 0, 0, 1, 0, 0, 0, 1},
                           {0, 0, 0, 1, 1, 1, 2, 2, 2}};  // the last is degenerate (collinear)

std::string write_binary(const std::string& name, const std::string& header, int count_in_header) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream f(path, std::ios::binary);
  char h[80] = {};
  std::memcpy(h, header.data(), std::min<std::size_t>(header.size(), 80));
  f.write(h, 80);
  const std::uint32_t n = std::uint32_t(count_in_header);
  f.write(reinterpret_cast<const char*>(&n), 4);
  for (const auto& t : kTris) {
    const float normal[3] = {0, 0, 1};
    f.write(reinterpret_cast<const char*>(normal), 12);
    f.write(reinterpret_cast<const char*>(t), 36);
    const std::uint16_t attr = 0;
    f.write(reinterpret_cast<const char*>(&attr), 2);
  }
  return path;
}

std::string write_ascii(const std::string& name) {
  const std::string path = testing::TempDir() + "/" + name;
  std::ofstream f(path);
  f << "solid test\n";
  for (const auto& t : kTris) {
    f << "  facet normal 0 0 1\n    outer loop\n";
    for (int k = 0; k < 3; ++k) f << "      vertex " << t[3 * k] << " " << t[3 * k + 1] << " " << t[3 * k + 2] << "\n";
    f << "    endloop\n  endfacet\n";
  }
  f << "endsolid test\n";
  return path;
}

}  // namespace

TEST(Stl, AsciiAndBinaryAgree) {
  const Surface a = read_stl(write_ascii("a.stl"));
  const Surface b = read_stl(write_binary("b.stl", "plain header", 3));
  EXPECT_FALSE(a.binary);
  EXPECT_TRUE(b.binary);
  EXPECT_EQ(a.size(), 2u);
  EXPECT_EQ(a.degenerate, 1u);
  EXPECT_EQ(b.degenerate, 1u);
  EXPECT_EQ(a.tri, b.tri);
}

TEST(Stl, BinaryWithSolidHeaderIsBinary) {
  const Surface s = read_stl(write_binary("solid.stl", "solid exported by a CAD tool", 3));
  EXPECT_TRUE(s.binary);
  EXPECT_EQ(s.size(), 2u);
}

TEST(Stl, SizeMismatchIsAnError) {
  const std::string path = write_binary("lying.stl", "binary", 5);
  try {
    read_stl(path);
    FAIL() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("5 triangles"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos);
  }
}

TEST(Stl, ShippedDemoBodyIsAClosedSphere) {
  const Surface s = read_stl(test::source_path("examples/hybrid/sphere.stl"));
  EXPECT_TRUE(s.binary);
  EXPECT_EQ(s.size(), 5120u);
  EXPECT_EQ(s.degenerate, 0u);
}
