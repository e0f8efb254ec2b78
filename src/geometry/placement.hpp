// Rigid placement of a body (and uniform scale), applied to its STL in this
// order: 1. scale by `scale` about the origin of the STL's frame;
// 2. rotate by `angle` degrees about the axis `axis` through `point`
//    (right-hand rule); 3. translate by `translate`.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "geometry/surface.hpp"

namespace immerse {

struct Placement {
  double scale = 1;
  std::array<double, 3> axis{0, 0, 1}, point{0, 0, 0};
  double angle = 0;  // degrees
  std::array<double, 3> translate{0, 0, 0};
};

// The placed copy of a surface.
Surface place(const Surface& s, const Placement& p);
// The same surface moved in place (no copy: a large surface's second set of
// pages is not faulted in).
Surface place(Surface&& s, const Placement& p);

// Several placements of one surface as one surface (the union of the
// positions, for refining around a body's whole range of motion).
Surface place_all(const Surface& s, const std::vector<Placement>& ps);

// One parameter of a placement swept over [from, to] in `steps` positions:
// "angle", "scale", "translate_x", "translate_y" or "translate_z".
std::vector<Placement> sweep(const Placement& base, const std::string& parameter, double from, double to,
                             int steps);

}  // namespace immerse
