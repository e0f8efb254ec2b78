// Inputs shared by the micro-benchmarks, made in memory so that they need no
// generated files: the suite's closed cylinder (axis z, diameter 1, caps at
// z0 and z1; scripts/make_cylinder_z_stl.py writes the same surface) and a
// uniform Cartesian box.
#pragma once
#include <cmath>
#include <random>
#include <vector>

#include "geometry/surface.hpp"
#include "io/mesh_input.hpp"

namespace immerse::bench {

// 2*segments*rings side triangles and 2*segments in the caps, outward.
inline Surface cylinder(int segments, int rings, double z0 = -0.25, double z1 = 1.25) {
  Surface s;
  s.file = "cylinder";
  auto ring = [&](int i, double z, double out[3]) {
    const double t = 2 * M_PI * (i % segments) / segments;
    out[0] = 0.5 * std::cos(t), out[1] = 0.5 * std::sin(t), out[2] = z;
  };
  auto add = [&](const double* a, const double* b, const double* c) {
    s.tri.insert(s.tri.end(), a, a + 3);
    s.tri.insert(s.tri.end(), b, b + 3);
    s.tri.insert(s.tri.end(), c, c + 3);
  };
  const double c0[3] = {0, 0, z0}, c1[3] = {0, 0, z1};
  for (int i = 0; i < segments; ++i) {
    for (int k = 0; k < rings; ++k) {
      const double za = z0 + (z1 - z0) * k / rings, zb = z0 + (z1 - z0) * (k + 1) / rings;
      double a0[3], a1[3], b0[3], b1[3];
      ring(i, za, a0), ring(i + 1, za, a1), ring(i, zb, b0), ring(i + 1, zb, b1);
      add(a0, a1, b1);
      add(a0, b1, b0);
    }
    double p0[3], p1[3], q0[3], q1[3];
    ring(i, z0, p0), ring(i + 1, z0, p1), ring(i, z1, q0), ring(i + 1, z1, q1);
    add(c0, p1, p0);
    add(c1, q0, q1);
  }
  return s;
}

// The suite's 1-million-triangle body: 1000 segments x 500 rings (+ caps).
inline Surface cylinder_1m() { return cylinder(1000, 500); }

inline Mesh box(Index n, double lo = 0, double hi = 1) {
  CartesianSpec spec;
  spec.lo = {lo, lo, lo};
  spec.hi = {hi, hi, hi};
  spec.cells = {n, n, n};
  return make_cartesian(spec);
}

// `n` points, uniform in [lo,hi]^3 (deterministic).
inline std::vector<double> random_points(std::size_t n, const double lo[3], const double hi[3]) {
  std::mt19937_64 rng(42);
  std::vector<double> p(3 * n);
  for (std::size_t i = 0; i < n; ++i)
    for (int d = 0; d < 3; ++d) p[3 * i + d] = std::uniform_real_distribution<double>(lo[d], hi[d])(rng);
  return p;
}

}  // namespace immerse::bench
