// Locating points in cells by brute force (bounding boxes and barycentric
// coordinates), independently of the body's tree: used to check that every
// cell a body's surface crosses reached the body's level.
#pragma once
#include <string>

#include "geometry/surface.hpp"
#include "mesh/mesh.hpp"

namespace immerse::test {

// Is p strictly inside cell c (barycentric margin `margin`)? The cell is the
// fan of tetrahedra from its centroid over its faces, quad faces split
// around their centre: the volume the crossing test uses.
bool point_in_cell(const Mesh& m, Index c, const double p[3], double margin);

struct LevelSamples {
  int samples = 0;
  int located = 0;    // (sample, cell) pairs found; points outside the domain or on faces are not
  int below = 0;      // of those, cells below the level
  std::string first;  // the first one below, for the message
};

// Samples points on the triangles of `s` (a random triangle, a uniform
// point on it) and counts the cells holding one whose level is below `level`.
LevelSamples sample_surface_levels(const Mesh& m, const Surface& s, int level, int samples, unsigned seed);

}  // namespace immerse::test
