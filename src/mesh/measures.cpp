#include "mesh/measures.hpp"

#include <algorithm>
#include <cmath>

namespace immerse {
namespace {

Vec3 sub(const double* a, const Vec3& o) { return {a[0] - o[0], a[1] - o[1], a[2] - o[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Six times the volume of the cone from o to triangle (a,b,c).
double cone6(const Vec3& a, const Vec3& b, const Vec3& c) { return dot(a, cross(b, c)); }

}  // namespace

Vec3 cell_centroid(const Mesh& m, Index c) {
  Vec3 s{0, 0, 0};
  auto cn = m.cell_nodes(c);
  for (Index n : cn)
    for (int d = 0; d < 3; ++d) s[d] += m.xyz[3 * n + d];
  for (int d = 0; d < 3; ++d) s[d] /= double(cn.size());
  return s;
}

double cell_volume(const Mesh& m, Index c) {
  // Divergence theorem over the faces (a quad as the mean of its two splits
  // into triangles: exact for a bilinear face), as cones from the cell's
  // corner 0: offsets of the cell's size, as accurate as from its centroid,
  // and the cones that corner is on vanish. A hexahedron takes 15 cones
  // instead of 24, its corners read once and no centroid: the summary's pass
  // over every cell took longer than the write it runs beside.
  const ShapeDef& s = shape(m.type[c]);
  const NodeId* cn = m.nodes.data() + m.offsets[c];
  const double* o = m.point(cn[0]);
  const Vec3 origin{o[0], o[1], o[2]};
  Vec3 p[kMaxCorners];
  p[0] = {0, 0, 0};
  for (int k = 1; k < s.corners; ++k) p[k] = sub(m.point(cn[k]), origin);
  double v6 = 0;
  for (int f = 0; f < s.faces; ++f) {
    const FaceDef& fd = s.face[f];
    int at = -1;
    for (int k = 0; k < fd.n; ++k)
      if (fd.v[k] == 0) at = k;
    const auto q = [&](int k) -> const Vec3& { return p[fd.v[k]]; };
    if (at >= 0) {
      // A triangle through corner 0 has no cone; of a quad's four, only the
      // one on its other three corners (in their cyclic order) is left.
      if (fd.n == 4) v6 += 0.5 * cone6(q((at + 1) % 4), q((at + 2) % 4), q((at + 3) % 4));
      continue;
    }
    if (fd.n == 3)
      v6 += cone6(q(0), q(1), q(2));
    else
      v6 += 0.5 * (cone6(q(0), q(1), q(2)) + cone6(q(0), q(2), q(3)) + cone6(q(0), q(1), q(3)) +
                   cone6(q(1), q(2), q(3)));
  }
  return v6 / 6.0;
}

Vec3 face_area_vector(const Mesh& m, const Index* nodes, int n) {
  const double* a = m.point(nodes[0]);
  const double* b = m.point(nodes[1]);
  const double* c = m.point(nodes[2]);
  if (n == 3) {
    Vec3 u{b[0] - a[0], b[1] - a[1], b[2] - a[2]}, v{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    Vec3 r = cross(u, v);
    return {0.5 * r[0], 0.5 * r[1], 0.5 * r[2]};
  }
  // Bilinear patch: half the cross product of the diagonals, exactly.
  const double* d = m.point(nodes[3]);
  Vec3 d1{c[0] - a[0], c[1] - a[1], c[2] - a[2]}, d2{d[0] - b[0], d[1] - b[1], d[2] - b[2]};
  Vec3 r = cross(d1, d2);
  return {0.5 * r[0], 0.5 * r[1], 0.5 * r[2]};
}

void cell_bbox(const Mesh& m, Index c, double lo[3], double hi[3]) {
  for (int d = 0; d < 3; ++d) {
    lo[d] = INFINITY;
    hi[d] = -INFINITY;
  }
  // std::min, not std::fmin: the coordinates are finite (the readers check),
  // and fmin's NaN rules make it a library call, a tenth of a mask's cut test.
  for (Index n : m.cell_nodes(c))
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], m.xyz[3 * n + d]);
      hi[d] = std::max(hi[d], m.xyz[3 * n + d]);
    }
}

double cell_size(const Mesh& m, Index c) { return std::cbrt(std::fabs(cell_volume(m, c))); }

}  // namespace immerse
