#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <string_view>

#include "core/default_init.hpp"
#include "core/error.hpp"
#include "geometry/surface.hpp"

namespace immerse {
namespace {

bool degenerate(const double* t) {
  // Exactly zero area: the cross product of two edges vanishes. Near-zero
  // triangles are kept: they are harmless for the exact intersection tests.
  const double u[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]};
  const double v[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
  const double c[3] = {u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2],
                       u[0] * v[1] - u[1] * v[0]};
  return c[0] == 0 && c[1] == 0 && c[2] == 0;
}

// `where` names the place for the error message; it is called only on an
// error, so the reader builds no string per triangle.
template <class Where>
void add_triangle(Surface& s, const double* t, Where&& where) {
  for (int i = 0; i < 9; ++i)
    if (!std::isfinite(t[i])) throw InputError(s.file, where() + ": non-finite coordinate");
  if (degenerate(t)) {
    ++s.degenerate;
    return;
  }
  s.tri.insert(s.tri.end(), t, t + 9);
}

void read_binary(Surface& s, std::string_view data, std::uint32_t n) {
  s.binary = true;
  s.tri.reserve(std::size_t(n) * 9);
  for (std::uint32_t i = 0; i < n; ++i) {
    const char* rec = data.data() + 84 + std::size_t(i) * 50;
    float f[12];
    std::memcpy(f, rec, sizeof f);  // normal, then 3 vertices (little-endian floats)
    double t[9];
    for (int k = 0; k < 9; ++k) t[k] = f[3 + k];
    add_triangle(s, t, [i] { return "triangle " + std::to_string(i + 1); });
  }
}

// Strict reader of the ASCII grammar:
//   solid [name] { facet normal x y z  outer loop  vertex x y z (x3)  endloop  endfacet }  endsolid
void read_ascii(Surface& s, const std::string& data) {
  std::istringstream in(data);
  std::string line;
  std::size_t lineno = 0, facets = 0;
  enum { Solid, Facet, Loop, Vertex, EndLoop, EndFacet } state = Solid;
  int nv = 0;
  double t[9];
  bool ended = false, any_solid = false;
  auto fail = [&](const std::string& what) {
    throw InputError(s.file, "line " + std::to_string(lineno) + ": " + what);
  };
  while (std::getline(in, line)) {
    ++lineno;
    std::istringstream ls(line);
    std::string word;
    if (!(ls >> word)) continue;
    if (state == Solid) {
      if (word == "solid") {
        state = Facet;
        ended = false;
        any_solid = true;
        continue;
      }
      fail("expected 'solid', found '" + word + "'");
    }
    if (state == Facet) {
      if (word == "endsolid") {
        state = Solid;
        ended = true;
        continue;
      }
      std::string normal;
      if (word != "facet" || !(ls >> normal) || normal != "normal")
        fail("expected 'facet normal' or 'endsolid', found '" + word + "'");
      state = Loop;
      continue;
    }
    if (state == Loop) {
      std::string loop;
      if (word != "outer" || !(ls >> loop) || loop != "loop") fail("expected 'outer loop'");
      state = Vertex;
      nv = 0;
      continue;
    }
    if (state == Vertex) {
      if (word != "vertex") fail("expected 'vertex', found '" + word + "'");
      std::string xs[3];
      if (!(ls >> xs[0] >> xs[1] >> xs[2])) fail("a vertex needs three coordinates");
      for (int k = 0; k < 3; ++k) {
        char* end = nullptr;
        t[3 * nv + k] = std::strtod(xs[k].c_str(), &end);
        if (end == xs[k].c_str() || *end != '\0') fail("bad coordinate '" + xs[k] + "'");
      }
      if (++nv == 3) state = EndLoop;
      continue;
    }
    if (state == EndLoop) {
      if (word != "endloop") fail("expected 'endloop' after three vertices");
      state = EndFacet;
      continue;
    }
    if (word != "endfacet") fail("expected 'endfacet'");
    ++facets;
    add_triangle(s, t, [lineno] { return "line " + std::to_string(lineno); });
    state = Facet;
  }
  if (!any_solid) throw InputError(s.file, "not an STL file");
  if (!ended) throw InputError(s.file, "truncated: missing 'endsolid' at end of file");
  if (facets == 0) throw InputError(s.file, "no triangles");
}

}  // namespace

Surface read_stl(const std::string& path) {
  std::error_code ec;
  const std::filesystem::file_status st = std::filesystem::status(path, ec);
  if (std::filesystem::is_directory(st)) throw InputError(path, "is a directory, not an STL file");
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path, "cannot open file");
  // One read into a buffer of the file's size: reading through a stream
  // iterator grows the string by doubling, copying and faulting it anew.
  // A pipe or a device has no size: it is read through the iterator. The
  // buffer comes from the pool (FillLater), whose pages the mesh takes over
  // afterwards: on the heap, which is never trimmed, the 1-million-triangle
  // file's 50 MB stayed resident under the run's peak.
  FillLater<char> bytes;
  if (std::filesystem::is_regular_file(st)) {
    const std::uintmax_t size = std::filesystem::file_size(path, ec);
    if (ec) throw InputError(path, "cannot read its size: " + ec.message());
    bytes.resize(std::size_t(size));
    if (!f.read(bytes.data(), std::streamsize(size)) || std::uintmax_t(f.gcount()) != size)
      throw InputError(path, "read error");
  } else {
    bytes.assign(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
    if (f.bad()) throw InputError(path, "read error");
  }
  const std::string_view data(bytes.data(), bytes.size());
  Surface s;
  s.file = path;
  if (data.empty()) throw InputError(path, "empty file");
  if (data.size() >= 84) {
    std::uint32_t n = 0;
    std::memcpy(&n, data.data() + 80, 4);
    if (data.size() == 84 + 50 * std::uint64_t(n)) {
      if (n == 0) throw InputError(path, "binary STL with no triangles");
      read_binary(s, data, n);
      if (s.size() == 0) throw InputError(path, "all triangles are degenerate");
      return s;
    }
  }
  // Not a consistent binary file: it must be ASCII.
  const auto first = data.find_first_not_of(" \t\r\n");
  if (first == std::string::npos || data.compare(first, 5, "solid") != 0) {
    if (data.size() >= 84) {
      std::uint32_t n = 0;
      std::memcpy(&n, data.data() + 80, 4);
      throw InputError(path, "not an STL file: size " + std::to_string(data.size()) +
                                 " bytes does not match the " + std::to_string(n) +
                                 " triangles its binary header declares (expected " +
                                 std::to_string(84 + 50 * std::uint64_t(n)) + ")");
    }
    throw InputError(path, "not an STL file (too short for binary, no 'solid' for ASCII)");
  }
  if (data.find('\0') != std::string::npos)
    throw InputError(path, "truncated or corrupt binary STL (size does not match its header)");
  // The grammar's reader parses a string: the buffer goes once it is one.
  const std::string text(data);
  FillLater<char>().swap(bytes);
  read_ascii(s, text);
  if (s.size() == 0) throw InputError(path, "all triangles are degenerate");
  return s;
}

}  // namespace immerse
