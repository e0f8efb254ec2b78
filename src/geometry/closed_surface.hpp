// Is a triangle soup a closed, consistently oriented surface: after joining
// vertices with equal coordinates, is every directed edge (a,b) used by
// exactly one triangle and its reverse (b,a) by exactly one other? Then the
// winding number is an integer off the surface and constant on each piece
// of space the surface leaves, even where the surface crosses itself, and
// the mask may take labels from regions where it would otherwise query.
// A gap, a hole, a flipped or duplicated triangle answers false.
#pragma once

#include "geometry/surface.hpp"

namespace immerse {

bool is_closed(const Surface& s);

}  // namespace immerse
