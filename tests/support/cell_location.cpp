#include "support/cell_location.hpp"

#include <array>
#include <random>
#include <vector>

#include "mesh/measures.hpp"

namespace immerse::test {
namespace {

using V = std::array<double, 3>;

double det3(const V& a, const V& b, const V& c) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}
V minus(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }

// Is p inside tetrahedron (a,b,c,d) with a relative margin?
bool in_tet(const V& p, const V& a, const V& b, const V& c, const V& d, double margin) {
  const double vol = det3(minus(b, a), minus(c, a), minus(d, a));
  const double l1 = det3(minus(b, p), minus(c, p), minus(d, p)) / vol;
  const double l2 = det3(minus(a, p), minus(d, p), minus(c, p)) / vol;
  const double l3 = det3(minus(a, p), minus(b, p), minus(d, p)) / vol;
  const double l4 = 1 - l1 - l2 - l3;
  return l1 > margin && l2 > margin && l3 > margin && l4 > margin;
}

}  // namespace

bool point_in_cell(const Mesh& m, Index c, const double p_[3], double margin) {
  const V p{p_[0], p_[1], p_[2]};
  const Vec3 o = cell_centroid(m, c);
  const ShapeDef& s = shape(m.type[c]);
  auto P = [&](Index i) { const double* q = m.point(i); return V{q[0], q[1], q[2]}; };
  for (int f = 0; f < s.faces; ++f) {
    Index fn[4];
    const int n = face_nodes(m, c, f, fn);
    if (n == 3) {
      if (in_tet(p, o, P(fn[0]), P(fn[1]), P(fn[2]), margin)) return true;
      continue;
    }
    V q{0, 0, 0};
    for (int k = 0; k < 4; ++k)
      for (int d = 0; d < 3; ++d) q[d] += m.point(fn[k])[d] / 4;
    for (int k = 0; k < 4; ++k)
      if (in_tet(p, o, q, P(fn[k]), P(fn[(k + 1) % 4]), margin)) return true;
  }
  return false;
}

LevelSamples sample_surface_levels(const Mesh& m, const Surface& s, int level, int samples, unsigned seed) {
  LevelSamples out;
  out.samples = samples;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  std::uniform_int_distribution<std::size_t> tri(0, s.size() - 1);
  std::vector<std::array<double, 6>> box(m.num_cells());
  for (Index c = 0; c < m.num_cells(); ++c) cell_bbox(m, c, box[c].data(), box[c].data() + 3);
  for (int i = 0; i < samples; ++i) {
    const double* t = s.tri.data() + 9 * tri(rng);
    double a = u(rng), b = u(rng);
    if (a + b > 1) a = 1 - a, b = 1 - b;
    double p[3];
    for (int d = 0; d < 3; ++d) p[d] = t[d] + a * (t[3 + d] - t[d]) + b * (t[6 + d] - t[d]);
    for (Index c = 0; c < m.num_cells(); ++c) {
      const auto& bx = box[c];
      if (p[0] < bx[0] || p[1] < bx[1] || p[2] < bx[2] || p[0] > bx[3] || p[1] > bx[4] || p[2] > bx[5]) continue;
      if (!point_in_cell(m, c, p, 1e-9)) continue;
      ++out.located;
      if (m.level[c] < level && out.below++ == 0)
        out.first = "sample " + std::to_string(i) + " in cell " + std::to_string(c) + " at level " +
                    std::to_string(m.level[c]) + " < " + std::to_string(level);
    }
  }
  return out;
}

}  // namespace immerse::test
