// Nearest point of a triangle surface, for the many point queries of the
// distance field and the distance bands: a bounding-box hierarchy in flat
// arrays (pre-order nodes, triangles copied in leaf order), walked
// nearer-child first inside a bound that shrinks as triangles are found.
//
// Why not CGAL's AABB tree, which does the crossing tests: its closest-point
// query starts every walk from a k-d tree of sample points and carries
// CGAL's generic traversal; near a 1-million-triangle wall it took 12 us per
// point (bench/micro, BM_distance). A query bounded by a cutoff, as the
// mask's distance and the bands ask, can stop at the root. Distances are
// values, not predicates: no exactness is lost by leaving CGAL here.
#pragma once
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/default_init.hpp"
#include "geometry/surface.hpp"

namespace immerse {

class DistanceTree {
public:
  explicit DistanceTree(const Surface& s);

  struct Nearest {
    double d2 = INFINITY;    // squared distance; the bound when nothing is nearer
    std::int32_t tri = -1;   // the surface's triangle, -1 when nothing is nearer than the bound
    bool interior = false;   // the nearest point lies inside the triangle (not on an edge or corner)
    double normal_side = 0;  // (p - nearest) . (triangle's area vector), for a face-interior nearest point
  };
  // The nearest triangle at squared distance below `bound2`. Thread-safe;
  // the walk depends on p alone, so the answer does not depend on threads.
  // (Starting the walk from the last point's nearest triangle, along runs of
  // mesh points, measured no faster: the walk's cost is the leaves whose
  // boxes the nearest distance reaches, not finding the first one.)
  Nearest nearest(const double p[3], double bound2 = INFINITY) const;

  std::size_t triangles() const { return id_.size(); }
  // A bound on the rounding of a computed distance d: its error grows with
  // the triangle (the offsets p - corner it is made of) and with d, not with
  // the coordinates, and stays far below 1e-12 (longest edge + d).
  double rounding(double d) const { return 1e-12 * (longest_edge_ + d); }

private:
  struct Node {
    double lo[3], hi[3];
    std::int32_t first;  // internal: right child (left is the next node); leaf: first triangle
    std::int32_t count;  // triangles of a leaf, 0 for an internal node
  };
  FillLater<Node> nodes_;  // every node is written by the build
  FillLater<double> tri_;         // 9 per triangle, in leaf order
  std::vector<std::int32_t> id_;  // the surface's index of each
  double longest_edge_ = 0;
};

}  // namespace immerse
