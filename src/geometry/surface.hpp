// A triangulated body surface, as read from an STL file.
#pragma once
#include <cstddef>
#include <string>
#include <vector>

#include "core/default_init.hpp"

namespace immerse {

struct Surface {
  std::string file;
  // #triangles*9: x0 y0 z0 x1 y1 z1 x2 y2 z2 per triangle. FillLater for
  // its allocator: a large surface's pages go to the mesh once it is indexed.
  FillLater<double> tri;
  std::size_t degenerate = 0;    // zero-area triangles skipped while reading
  bool binary = false;
  std::size_t size() const { return tri.size() / 9; }
};

// Reads an ASCII or binary STL. Binary is recognised by its size
// (84 + 50*n bytes, n from the header), not by the word "solid", which many
// binary exporters write too. Malformed or truncated files, and non-finite
// coordinates, raise InputError naming the file and the place.
Surface read_stl(const std::string& path);

}  // namespace immerse
