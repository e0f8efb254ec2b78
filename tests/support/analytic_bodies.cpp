#include "support/analytic_bodies.hpp"

#include <algorithm>
#include <cmath>

#include "support/fixtures.hpp"

namespace immerse::test {
namespace {

using V = std::array<double, 3>;

V to_local(const BodySpec& s, const double p[3]) {
  const auto R = rotation_matrix(s.rotation);
  const V d{p[0] - s.centre[0], p[1] - s.centre[1], p[2] - s.centre[2]};
  V q{};
  for (int i = 0; i < 3; ++i) q[i] = R[i] * d[0] + R[3 + i] * d[1] + R[6 + i] * d[2];  // R^T d
  return q;
}

void place(Surface& surf, const BodySpec& s) {
  const auto R = rotation_matrix(s.rotation);
  for (std::size_t i = 0; i < surf.tri.size(); i += 3) {
    const V q{surf.tri[i], surf.tri[i + 1], surf.tri[i + 2]};
    for (int d = 0; d < 3; ++d) surf.tri[i + d] = s.centre[d] + R[3 * d] * q[0] + R[3 * d + 1] * q[1] + R[3 * d + 2] * q[2];
  }
}

// Local shapes, centred at the origin.
double sdf_local(const BodySpec& s, const V& p) {
  switch (s.kind) {
    case BodyKind::Sphere: return std::sqrt(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]) - s.size[0];
    case BodyKind::Torus: return std::hypot(std::hypot(p[0], p[1]) - s.size[0], p[2]) - s.size[1];
    case BodyKind::Plate: {  // exact box distance
      double out = 0, in = -INFINITY;
      for (int d = 0; d < 3; ++d) {
        const double q = std::fabs(p[d]) - s.size[d];
        out += std::max(q, 0.0) * std::max(q, 0.0);
        in = std::max(in, q);
      }
      return in > 0 ? std::sqrt(out) : in;
    }
    case BodyKind::Airfoil: {
      const double chord = s.size[0], half_span = s.size[1] / 2, x = p[0] + chord / 2;
      if (x <= 0) return -x;
      if (x >= chord) return x - chord;
      const double h = naca_half_thickness(s.size[2], chord, x);
      const bool in = std::fabs(p[1]) < half_span && std::fabs(p[2]) < h;
      const double d = std::min({x, chord - x, std::fabs(std::fabs(p[1]) - half_span), std::fabs(std::fabs(p[2]) - h)});
      return in ? -d : d;
    }
  }
  return 0;
}

Surface local_surface(const BodySpec& s) {
  switch (s.kind) {
    case BodyKind::Sphere: return sphere_surface(0, 0, 0, s.size[0], s.resolution);
    case BodyKind::Torus: return torus_surface(0, 0, 0, s.size[0], s.size[1], s.resolution, std::max(6, s.resolution / 2));
    case BodyKind::Airfoil: {
      Surface a = naca_surface(s.size[2], s.size[0], s.resolution, -s.size[1] / 2, s.size[1] / 2);
      for (std::size_t i = 0; i < a.tri.size(); i += 3) a.tri[i] -= s.size[0] / 2;  // centre the chord
      return a;
    }
    case BodyKind::Plate: {
      Surface b;
      b.file = "plate";
      const double* h = s.size.data();
      const int f[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7}, {0, 1, 5}, {0, 5, 4},
                            {1, 2, 6}, {1, 6, 5}, {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
      const int v[8][3] = {{-1, -1, -1}, {1, -1, -1}, {1, 1, -1}, {-1, 1, -1},
                           {-1, -1, 1},  {1, -1, 1},  {1, 1, 1},  {-1, 1, 1}};
      for (const auto& t : f)
        for (int k : t)
          for (int d = 0; d < 3; ++d) b.tri.push_back(v[k][d] * h[d]);
      return b;
    }
  }
  return {};
}

// Largest |sdf| over a grid of points on each triangle (the worst sits inside
// a triangle), with a margin for the grid.
double measured_error(const BodySpec& s, const Surface& local) {
  double e = 0;
  const int n = 8;
  for (std::size_t t = 0; t < local.size(); ++t) {
    const double* a = local.tri.data() + 9 * t;
    for (int i = 0; i <= n; ++i)
      for (int j = 0; i + j <= n; ++j) {
        const double u = double(i) / n, v = double(j) / n;
        V p;
        for (int d = 0; d < 3; ++d) p[d] = a[d] + u * (a[3 + d] - a[d]) + v * (a[6 + d] - a[d]);
        e = std::max(e, std::fabs(sdf_local(s, p)));
      }
  }
  return 1.5 * e;
}

// The airfoil's skin between stations is a chord of the analytic curve; the
// vertical gap is largest inside a segment, sampled finely here.
double airfoil_error(const BodySpec& s) {
  const double chord = s.size[0], t = s.size[2];
  const int n = s.resolution;
  double e = 0;
  for (int i = 0; i < n; ++i) {
    const double x0 = chord * 0.5 * (1 - std::cos(M_PI * i / n)), x1 = chord * 0.5 * (1 - std::cos(M_PI * (i + 1) / n));
    const double h0 = naca_half_thickness(t, chord, x0), h1 = i + 1 == n ? 0 : naca_half_thickness(t, chord, x1);
    for (int k = 1; k < 64; ++k) {
      const double x = x0 + (x1 - x0) * k / 64;
      e = std::max(e, std::fabs(naca_half_thickness(t, chord, x) - (h0 + (h1 - h0) * k / 64)));
    }
  }
  return 1.2 * e;
}

}  // namespace

const char* body_kind_name(BodyKind k) {
  switch (k) {
    case BodyKind::Sphere: return "sphere";
    case BodyKind::Torus: return "torus";
    case BodyKind::Airfoil: return "airfoil";
    case BodyKind::Plate: return "plate";
  }
  return "?";
}

bool parse_body_kind(const std::string& s, BodyKind* k) {
  for (BodyKind b : {BodyKind::Sphere, BodyKind::Torus, BodyKind::Airfoil, BodyKind::Plate})
    if (s == body_kind_name(b)) {
      *k = b;
      return true;
    }
  return false;
}

std::array<double, 9> rotation_matrix(const std::array<double, 4>& q0) {
  const double n = std::sqrt(q0[0] * q0[0] + q0[1] * q0[1] + q0[2] * q0[2] + q0[3] * q0[3]);
  const double w = q0[0] / n, x = q0[1] / n, y = q0[2] / n, z = q0[3] / n;
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

double AnalyticBody::sdf(const double p[3]) const { return sdf_local(spec, to_local(spec, p)); }

AnalyticBody make_body(const BodySpec& s) {
  AnalyticBody b;
  b.spec = s;
  const Surface local = local_surface(s);
  b.err = s.kind == BodyKind::Airfoil ? airfoil_error(s) : measured_error(s, local);
  b.surface = local;
  b.surface.file = body_kind_name(s.kind);
  place(b.surface, s);
  return b;
}

}  // namespace immerse::test
