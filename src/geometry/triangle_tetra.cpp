#include "geometry/triangle_tetra.hpp"

#include <CGAL/intersections.h>

namespace immerse {

using Point = ExactKernel::Point_3;

CGAL::Orientation orientation(const Point& a, const Point& b, const Point& c, const Point& d) {
  const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]},
               w[3] = {d[0] - a[0], d[1] - a[1], d[2] - a[2]};
  CGAL::Orientation o;
  const bool tiny = has_tiny(u) | has_tiny(v) | has_tiny(w);
  return !tiny && orientation_in_doubles(u, v, w, o) ? o : CGAL::orientation(a, b, c, d);
}

Contact triangle_tetra_contact(const ExactKernel::Triangle_3& t, const Point* const v[4], CGAL::Orientation tet,
                               const std::int8_t side[4]) {
  // They meet where an edge of the tetrahedron, its ends strictly on both
  // sides of t's plane, passes through t's interior: the line through the
  // edge sees t's three edges turn the same way (the signed volumes of the
  // edge with each of them share one sign, none 0).
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      if (side[i] * side[j] >= 0) continue;
      const CGAL::Orientation o = orientation(*v[i], *v[j], t[0], t[1]);
      if (o != CGAL::COPLANAR && orientation(*v[i], *v[j], t[1], t[2]) == o && orientation(*v[i], *v[j], t[2], t[0]) == o)
        return Contact::Meets;
    }
  // They do not where t's corners all lie strictly outside one face's plane.
  // Each face's corners, then the corner opposite: the tetrahedron's own
  // orientation with its points in that order, which an odd permutation
  // (the first and third rows) turns over, gives the inner side.
  static constexpr int kFace[4][4] = {{1, 2, 3, 0}, {0, 2, 3, 1}, {0, 1, 3, 2}, {0, 1, 2, 3}};
  static constexpr bool kOdd[4] = {true, false, true, false};
  for (int i = 0; i < 4; ++i) {
    const int* f = kFace[i];
    const CGAL::Orientation outer = kOdd[i] ? tet : CGAL::opposite(tet);
    bool outside = true;
    for (int k = 0; k < 3 && outside; ++k) outside = orientation(*v[f[0]], *v[f[1]], *v[f[2]], t[k]) == outer;
    if (outside) return Contact::Misses;
  }
  return Contact::Unsure;
}

bool triangle_meets_tetra(const ExactKernel::Triangle_3& t, const Point* const v[4], CGAL::Orientation tet,
                          const std::int8_t side[4]) {
  const Contact c = triangle_tetra_contact(t, v, tet, side);
  if (c != Contact::Unsure) return c == Contact::Meets;
  return CGAL::do_intersect(t, ExactKernel::Tetrahedron_3(*v[0], *v[1], *v[2], *v[3]));
}

}  // namespace immerse
