// Generalized winding number of a triangle soup (Jacobson et al. 2013),
// evaluated hierarchically as Barill et al. (SIGGRAPH 2018) do: a bounding
// volume hierarchy over the triangles, where a cluster far enough from the
// query counts as one dipole (its area-weighted normal at its centre) and
// near clusters are summed exactly, triangle by triangle (solid angles).
// The far field is expanded to second order (dipole plus its first moment):
// at the default accuracy w is off by a few hundredths at most, which does
// not move a point across the 1/2 threshold away from the surface (near it,
// clusters are summed exactly).
//
// w(p) is 1 inside and 0 outside a closed, outward-oriented surface, whatever
// the query hits (there is no ray: edges and vertices are not special). On a
// damaged surface (small holes, duplicated or flipped triangles) it degrades
// smoothly, and thresholding at 1/2 gives the answer a person would.
// Limits: a point on the surface itself gets about 1/2 (either side); a large
// hole or a surface that is not closed at all has no inside to speak of.
#pragma once
#include <array>
#include <cstdint>
#include <functional>
#include <vector>

#include "core/default_init.hpp"
#include "geometry/surface.hpp"

namespace immerse {

class WindingNumber {
public:
  // `accuracy`: a cluster is approximated when the query is farther than
  // accuracy x its radius from its centre (Barill's beta; 2 by default).
  explicit WindingNumber(const Surface& s, double accuracy = 2.0);
  // The same tree over n triangles given one by one (triangle(i): its 9
  // coordinates), without a Surface to hold them: from a BodyIndex's copy.
  WindingNumber(std::int32_t n, const std::function<std::array<double, 9>(std::int32_t)>& triangle,
                double accuracy = 2.0);

  // Thread-safe.
  double operator()(const double p[3]) const;
  bool inside(const double p[3]) const { return (*this)(p) >= 0.5; }

private:
  struct Node {
    double centre[3];   // area-weighted centroid of the cluster
    double normal[3];   // sum of the triangles' area vectors
    double moment[9];   // sum of area vector (x) (centroid - centre): second-order term
    double radius;      // of a ball about `centre` holding every vertex
    std::int32_t first, count;  // triangles [first, first+count) of `tri_`
    std::int32_t left, right;   // children, -1 for a leaf
  };
  double exact(std::int32_t first, std::int32_t count, const double p[3]) const;

  FillLater<double> tri_;  // 9 per triangle, in leaf order: a node's are contiguous
  FillLater<Node> nodes_;  // every node is written by the build
  double beta_;
};

}  // namespace immerse
