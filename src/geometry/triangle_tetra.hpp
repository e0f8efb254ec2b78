// The triangle/tetrahedron test of the crossing tests (BodyIndex::crosses
// on cells that are not axis-aligned boxes), from orientations that are
// exact and mostly decided in doubles. CGAL's own do_intersect for these
// two has no static filter: it runs in interval arithmetic, and on the
// hybrid case it was the largest part of the cut test. Internal to
// geometry/ (CGAL types); the tests check it against CGAL's.
#pragma once
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace immerse {

using ExactKernel = CGAL::Exact_predicates_inexact_constructions_kernel;

// Is a component of x below 2^-300 without being 0? Shewchuk's bound below
// holds only where no product underflows, and with every factor 0 or above
// 2^-300 none does (a test with corners ulps off 0 found a wrong sign
// without this guard). By the bits, branch-free: 0 < |x| < 2^-300 exactly
// when bits(|x|) - 1, unsigned, lies below bits(2^-300) - 1.
inline bool has_tiny(const double x[3]) {
  constexpr std::uint64_t limit = std::uint64_t(1023 - 300) << 52;  // the bits of 2^-300
  bool tiny = false;
  for (int d = 0; d < 3; ++d) {
    std::uint64_t b;
    std::memcpy(&b, &x[d], sizeof b);
    b &= ~(std::uint64_t(1) << 63);
    tiny |= b - 1 < limit - 1;
  }
  return tiny;
}

// The sign of det[u, v, w], where u, v, w are differences b - a, c - a,
// d - a computed in doubles, when it exceeds Shewchuk's forward error bound
// for this very expression (orient3d, errboundA = (7 + 56 eps) eps times
// the permanent; Shewchuk 1997): then it is CGAL::orientation(a, b, c, d).
// Returns false when the bound leaves the sign open. The caller has checked
// that no component is tiny (has_tiny). Overflow gives infinities or NaN,
// which no comparison below trusts.
inline bool orientation_in_doubles(const double u[3], const double v[3], const double w[3], CGAL::Orientation& o) {
  constexpr double eps = 0x1p-53;
  constexpr double bound = (7.0 + 56.0 * eps) * eps;
  // Expansion along the first column, as orient3d: rows u, v, w.
  const double vw = v[1] * w[2] - v[2] * w[1], wu = w[1] * u[2] - w[2] * u[1], uv = u[1] * v[2] - u[2] * v[1];
  const double det = u[0] * vw + v[0] * wu + w[0] * uv;
  const double perm = (std::fabs(v[1] * w[2]) + std::fabs(v[2] * w[1])) * std::fabs(u[0]) +
                      (std::fabs(w[1] * u[2]) + std::fabs(w[2] * u[1])) * std::fabs(v[0]) +
                      (std::fabs(u[1] * v[2]) + std::fabs(u[2] * v[1])) * std::fabs(w[0]);
  if (det > bound * perm) {
    o = CGAL::POSITIVE;
    return true;
  }
  if (-det > bound * perm) {
    o = CGAL::NEGATIVE;
    return true;
  }
  return false;
}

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
