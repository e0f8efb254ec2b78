// Is a triangle soup a closed, consistently oriented surface: after joining
// vertices with equal coordinates, is every directed edge (a,b) used by
// exactly one triangle and its reverse (b,a) by exactly one other? Then the
// winding number is an integer off the surface and constant on each piece
// of space the surface leaves, even where the surface crosses itself, and
// the mask may take labels from regions where it would otherwise query.
// A gap, a hole, a flipped or duplicated triangle answers false.
#pragma once

#include <cstdint>

#include "geometry/surface.hpp"

namespace immerse {

bool is_closed(const Surface& s);

// The same answer with another hash of a point's coordinates: the hash
// decides only how fast (points that share one are told apart by their
// coordinates). For the tests, which make hashes collide.
using PointHash = std::uint64_t (*)(const double* p);
bool is_closed_with_hash(const Surface& s, PointHash hash);

}  // namespace immerse
