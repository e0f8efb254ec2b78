#include "geometry/winding_number.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geometry/median_tree.hpp"

namespace immerse {
namespace {

constexpr std::int32_t kLeafSize = 8;
// Area vector (half the cross product of two edges) of triangle t.
void area_vector(const double* t, double out[3]) {
  const double u[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]};
  const double v[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
  out[0] = 0.5 * (u[1] * v[2] - u[2] * v[1]);
  out[1] = 0.5 * (u[2] * v[0] - u[0] * v[2]);
  out[2] = 0.5 * (u[0] * v[1] - u[1] * v[0]);
}

// Solid angle of triangle (a,b,c) seen from the origin (Van Oosterom and
// Strackee), signed by the triangle's orientation. Zero for a query on the
// triangle's plane through it (numerator 0), which is the right limit.
double solid_angle(const double* a, const double* b, const double* c) {
  const double la = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
  const double lb = std::sqrt(b[0] * b[0] + b[1] * b[1] + b[2] * b[2]);
  const double lc = std::sqrt(c[0] * c[0] + c[1] * c[1] + c[2] * c[2]);
  const double det = a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) +
                     a[2] * (b[0] * c[1] - b[1] * c[0]);
  const double ab = a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
  const double bc = b[0] * c[0] + b[1] * c[1] + b[2] * c[2];
  const double ca = c[0] * a[0] + c[1] * a[1] + c[2] * a[2];
  const double den = la * lb * lc + ab * lc + bc * la + ca * lb;
  if (det == 0 && den <= 0) return 0;  // the query lies on the triangle
  return 2 * std::atan2(det, den);
}

}  // namespace

WindingNumber::WindingNumber(const Surface& s, double accuracy)
    : WindingNumber(
          std::int32_t(s.size()),
          [&](std::int32_t i) {
            std::array<double, 9> t;
            std::copy_n(&s.tri[9 * std::size_t(i)], 9, t.data());
            return t;
          },
          accuracy) {}

WindingNumber::WindingNumber(std::int32_t n, const std::function<std::array<double, 9>(std::int32_t)>& triangle,
                             double accuracy)
    : beta_(accuracy) {
  FillLater<TreeItem> items = tree_items(n, triangle);
  if (n == 0) return;
  nodes_.resize(std::size_t(median_tree_size(n, kLeafSize)));
  tri_.resize(9 * std::size_t(n));
  FillLater<double> area(nodes_.size());  // of each node's triangles
  // Sums of the leaves, then of the children: the centre is the
  // area-weighted mean of the children's, and the moment about it follows
  // from theirs, M = sum (M_c + N_c (x) (C_c - C)).
  build_median_tree(
      items, kLeafSize,
      [&](std::int32_t id, std::int32_t first, std::int32_t count) {
        Node nd{};
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY}, a_sum = 0;
        double nrm[kLeafSize][3];  // each triangle's area vector, for the centre and then the moment
        for (std::int32_t k = first; k < first + count; ++k) {
          double* t = &tri_[9 * std::size_t(k)];
          const std::array<double, 9> given = triangle(items[k].id);
          std::copy_n(given.data(), 9, t);  // the triangles in leaf order
          double* n = nrm[k - first];
          area_vector(t, n);
          const double a = std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
          for (int d = 0; d < 3; ++d) {
            const double c = items[k].c[d] / 3;
            nd.normal[d] += n[d];
            nd.centre[d] += a * c;
            lo[d] = std::min(lo[d], c);
            hi[d] = std::max(hi[d], c);
          }
          a_sum += a;
        }
        for (int d = 0; d < 3; ++d) nd.centre[d] = a_sum > 0 ? nd.centre[d] / a_sum : 0.5 * (lo[d] + hi[d]);
        for (std::int32_t k = first; k < first + count; ++k)
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
              nd.moment[3 * i + j] += nrm[k - first][i] * (items[k].c[j] / 3 - nd.centre[j]);
        nd.first = first;
        nd.count = count;
        nd.left = nd.right = -1;
        nodes_[id] = nd;
        area[id] = a_sum;
      },
      [&](std::int32_t id, std::int32_t first, std::int32_t count, std::int32_t left, std::int32_t right,
          const double* lo, const double* hi) {
        Node nd{};
        const Node& L = nodes_[left];
        const Node& R = nodes_[right];
        const double a = area[left] + area[right];
        for (int d = 0; d < 3; ++d) {
          nd.normal[d] = L.normal[d] + R.normal[d];
          // lo and hi bound the centroids' sums: a third of their middle.
          nd.centre[d] = a > 0 ? (area[left] * L.centre[d] + area[right] * R.centre[d]) / a : (lo[d] + hi[d]) / 6;
        }
        for (const Node* c : {&L, &R})
          for (int i = 0; i < 3; ++i)
            for (int j = 0; j < 3; ++j)
              nd.moment[3 * i + j] += c->moment[3 * i + j] + c->normal[i] * (c->centre[j] - nd.centre[j]);
        nd.first = first;
        nd.count = count;
        nd.left = left;
        nd.right = right;
        nodes_[id] = nd;
        area[id] = a;
      });
  // Radii last, each over its node's contiguous triangles: exact (every
  // vertex), which keeps the balls, and so the near field, as small as
  // they can be.
  tbb::parallel_for(std::size_t(0), nodes_.size(), [&](std::size_t id) {
    Node& nd = nodes_[id];
    double r2 = 0;
    for (std::size_t v = 3 * std::size_t(nd.first); v < 3 * std::size_t(nd.first + nd.count); ++v) {
      const double dx = tri_[3 * v] - nd.centre[0], dy = tri_[3 * v + 1] - nd.centre[1], dz = tri_[3 * v + 2] - nd.centre[2];
      r2 = std::max(r2, dx * dx + dy * dy + dz * dz);
    }
    nd.radius = std::sqrt(r2);
  });
}

double WindingNumber::exact(std::int32_t first, std::int32_t count, const double p[3]) const {
  double w = 0;
  for (std::int32_t k = first; k < first + count; ++k) {
    const double* t = &tri_[9 * std::size_t(k)];
    const double a[3] = {t[0] - p[0], t[1] - p[1], t[2] - p[2]};
    const double b[3] = {t[3] - p[0], t[4] - p[1], t[5] - p[2]};
    const double c[3] = {t[6] - p[0], t[7] - p[1], t[8] - p[2]};
    w += solid_angle(a, b, c);
  }
  return w;
}

double WindingNumber::operator()(const double p[3]) const {
  if (nodes_.empty()) return 0;
  double omega = 0;  // total solid angle
  std::int32_t stack[128];
  int top = 0;
  stack[top++] = 0;
  while (top > 0) {
    const Node& nd = nodes_[stack[--top]];
    const double r[3] = {nd.centre[0] - p[0], nd.centre[1] - p[1], nd.centre[2] - p[2]};
    const double dist = std::sqrt(r[0] * r[0] + r[1] * r[1] + r[2] * r[2]);
    if (dist > beta_ * nd.radius) {
      // Far: Taylor expansion of the dipole kernel about the centre,
      // N.grad G(r) + H(r):M with H = I/d^3 - 3 r r^T/d^5 (times 4 pi).
      const double d3 = dist * dist * dist, d5 = d3 * dist * dist;
      const double* M = nd.moment;
      double rMr = 0;
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) rMr += r[i] * M[3 * i + j] * r[j];
      omega += (r[0] * nd.normal[0] + r[1] * nd.normal[1] + r[2] * nd.normal[2]) / d3 +
               (M[0] + M[4] + M[8]) / d3 - 3 * rMr / d5;
    } else if (nd.left < 0 || top + 2 > 128) {
      omega += exact(nd.first, nd.count, p);
    } else {
      stack[top++] = nd.left;
      stack[top++] = nd.right;
    }
  }
  return omega / (4 * std::numbers::pi);
}

}  // namespace immerse
