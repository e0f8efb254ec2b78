// Orientations in doubles where Shewchuk's forward error bound decides
// their sign: the filters in front of CGAL's exact predicates in the
// crossing tests (geometry/triangle_tetra, BodyIndex). Each returns false
// where the bound leaves the sign open; the caller then asks CGAL.
#pragma once
#include <CGAL/enum.h>

#include <cmath>
#include <cstdint>
#include <cstring>

namespace immerse {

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

// The sign of a 3x3 determinant computed as orient3d computes it, from
// differences of input coordinates, where it exceeds Shewchuk's forward
// error bound errboundA = (7 + 56 eps) eps times the permanent `perm` (the
// same sum with every product's magnitude).
inline bool sign_beyond_bound(double det, double perm, CGAL::Orientation& o) {
  constexpr double eps = 0x1p-53;
  constexpr double bound = (7.0 + 56.0 * eps) * eps;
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

// The sign of det[u, v, w], where u, v, w are differences b - a, c - a,
// d - a computed in doubles, when it exceeds Shewchuk's forward error bound
// for this very expression (orient3d, errboundA = (7 + 56 eps) eps times
// the permanent; Shewchuk 1997): then it is CGAL::orientation(a, b, c, d).
// Returns false when the bound leaves the sign open. The caller has checked
// that no component is tiny (has_tiny). Overflow gives infinities or NaN,
// which no comparison of sign_beyond_bound trusts.
inline bool orientation_in_doubles(const double u[3], const double v[3], const double w[3], CGAL::Orientation& o) {
  // Expansion along the first column, as orient3d: rows u, v, w.
  const double vw = v[1] * w[2] - v[2] * w[1], wu = w[1] * u[2] - w[2] * u[1], uv = u[1] * v[2] - u[2] * v[1];
  const double det = u[0] * vw + v[0] * wu + w[0] * uv;
  const double perm = (std::fabs(v[1] * w[2]) + std::fabs(v[2] * w[1])) * std::fabs(u[0]) +
                      (std::fabs(w[1] * u[2]) + std::fabs(w[2] * u[1])) * std::fabs(v[0]) +
                      (std::fabs(u[1] * v[2]) + std::fabs(u[2] * v[1])) * std::fabs(w[0]);
  return sign_beyond_bound(det, perm, o);
}

// The orientations of many segments a-x against one triangle's edges:
// CGAL::orientation(a, x, t_i, t_j) = sign det[x - a, t_i - a, t_j - a]
// = sign (x - a) . ((t_i - a) x (t_j - a)). The cross products (the 2x2
// minors) are made once per triangle and each segment costs a dot product:
// the same expression as orient3d's, expanded along the row x - a, so the
// same bound holds. Every difference is one rounded subtraction of input
// coordinates, as the bound assumes.
struct EdgeMinors {
  double c[3][3];     // edge k = (t_k, t_k+1): (t_k - a) x (t_k+1 - a)
  double perm[3][3];  // the magnitudes of each minor's two products
  bool tiny;          // some t_k - a has a tiny component: every sign to CGAL

  EdgeMinors(const double a[3], const double* t) {
    double w[3][3];
    for (int k = 0; k < 3; ++k)
      for (int d = 0; d < 3; ++d) w[k][d] = t[3 * k + d] - a[d];
    tiny = has_tiny(w[0]) | has_tiny(w[1]) | has_tiny(w[2]);
    for (int k = 0; k < 3; ++k) {
      const double* p = w[k];
      const double* q = w[(k + 1) % 3];
      for (int d = 0; d < 3; ++d) {
        const int d1 = (d + 1) % 3, d2 = (d + 2) % 3;
        c[k][d] = p[d1] * q[d2] - p[d2] * q[d1];
        perm[k][d] = std::fabs(p[d1] * q[d2]) + std::fabs(p[d2] * q[d1]);
      }
    }
  }
  // The sign for edge k and the direction d = x - a (d not tiny), if the
  // bound decides it.
  bool sign(int k, const double d[3], CGAL::Orientation& o) const {
    const double det = d[0] * c[k][0] + d[1] * c[k][1] + d[2] * c[k][2];
    const double p = std::fabs(d[0]) * perm[k][0] + std::fabs(d[1]) * perm[k][1] + std::fabs(d[2]) * perm[k][2];
    return sign_beyond_bound(det, p, o);
  }
};

}  // namespace immerse
