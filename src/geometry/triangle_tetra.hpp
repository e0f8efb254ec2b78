// The triangle/tetrahedron test of the crossing tests (BodyIndex::crosses
// on cells that are not axis-aligned boxes), from orientations that are
// exact and mostly decided in doubles. CGAL's own do_intersect for these
// two has no static filter: it runs in interval arithmetic, and on the
// hybrid case it was the largest part of the cut test. Internal to
// geometry/ (CGAL types); the tests check it against CGAL's.
#pragma once
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cstdint>

#include "geometry/orientation.hpp"

namespace immerse {

using ExactKernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// CGAL::orientation(a, b, c, d), exactly, in doubles where they decide.
CGAL::Orientation orientation(const ExactKernel::Point_3& a, const ExactKernel::Point_3& b,
                              const ExactKernel::Point_3& c, const ExactKernel::Point_3& d);

// Does triangle t meet the tetrahedron (v[0], v[1], v[2], v[3])? `tet` is
// its orientation (orientation(v[0], v[1], v[2], v[3]), not COPLANAR: the
// caller has it from its test for a degenerate one), and side[k] the side
// of v[k] of t's plane (CGAL::orientation(t[0], t[1], t[2], v[k])), which
// the caller has too. The cases a few orientations settle: an edge of the
// tetrahedron through t's interior (they meet), t strictly outside a face's
// plane (they do not); Unsure for the rest (edges and corners touching, t
// beside an edge).
enum class Contact { Meets, Misses, Unsure };
Contact triangle_tetra_contact(const ExactKernel::Triangle_3& t, const ExactKernel::Point_3* const v[4],
                               CGAL::Orientation tet, const std::int8_t side[4]);

// CGAL::do_intersect(t, tetrahedron v), exactly: the cases above, then
// CGAL's test for the unsure ones.
bool triangle_meets_tetra(const ExactKernel::Triangle_3& t, const ExactKernel::Point_3* const v[4],
                          CGAL::Orientation tet, const std::int8_t side[4]);

}  // namespace immerse
