#include "geometry/winding_number.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace immerse {
namespace {

constexpr std::int32_t kLeafSize = 8;
// Subtrees above this many triangles are built as parallel tasks.
constexpr std::int32_t kParallelBuild = 1 << 14;

// Nodes of the tree over `count` triangles (median splits down to leaves):
// with it, each subtree's place in the pre-order array is known up front.
std::int32_t tree_size(std::int32_t count) {
  return count <= kLeafSize ? 1 : 1 + tree_size(count / 2) + tree_size(count - count / 2);
}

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

WindingNumber::WindingNumber(const Surface& s, double accuracy) : beta_(accuracy) {
  const std::int32_t n = std::int32_t(s.size());
  if (n == 0) return;
  std::vector<double> centroid(3 * std::size_t(n));
  std::vector<std::int32_t> order(n);
  tbb::parallel_for(std::int32_t(0), n, [&](std::int32_t i) {
    const double* t = &s.tri[9 * std::size_t(i)];
    for (int d = 0; d < 3; ++d) centroid[3 * std::size_t(i) + d] = (t[d] + t[3 + d] + t[6 + d]) / 3;
    order[i] = i;
  });
  nodes_.resize(std::size_t(tree_size(n)));
  build(0, 0, n, s.tri, order, centroid);
  // The triangles in leaf order: each node's are contiguous from here on.
  tri_.resize(s.tri.size());
  tbb::parallel_for(std::int32_t(0), n, [&](std::int32_t k) {
    std::copy_n(&s.tri[9 * std::size_t(order[k])], 9, &tri_[9 * std::size_t(k)]);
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

// Fills node `id` over triangles [first, first+count) of `order` and its
// subtree; returns the cluster's area. Sums of the leaves, then of the
// children: the centre is the area-weighted mean of the children's, and the
// moment about it follows from theirs, M = sum (M_c + N_c (x) (C_c - C)).
double WindingNumber::build(std::int32_t id, std::int32_t first, std::int32_t count, const std::vector<double>& tri,
                            std::vector<std::int32_t>& order, const std::vector<double>& centroid) {
  Node nd{};
  double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
  for (std::int32_t k = first; k < first + count; ++k)
    for (int d = 0; d < 3; ++d) {
      lo[d] = std::min(lo[d], centroid[3 * std::size_t(order[k]) + d]);
      hi[d] = std::max(hi[d], centroid[3 * std::size_t(order[k]) + d]);
    }
  nd.first = first;
  nd.count = count;
  nd.left = nd.right = -1;
  double area = 0;
  if (count <= kLeafSize) {
    for (std::int32_t k = first; k < first + count; ++k) {
      const double* t = &tri[9 * std::size_t(order[k])];
      double nrm[3];
      area_vector(t, nrm);
      const double a = std::sqrt(nrm[0] * nrm[0] + nrm[1] * nrm[1] + nrm[2] * nrm[2]);
      for (int d = 0; d < 3; ++d) {
        nd.normal[d] += nrm[d];
        nd.centre[d] += a * centroid[3 * std::size_t(order[k]) + d];
      }
      area += a;
    }
    for (int d = 0; d < 3; ++d) nd.centre[d] = area > 0 ? nd.centre[d] / area : 0.5 * (lo[d] + hi[d]);
    for (std::int32_t k = first; k < first + count; ++k) {
      double nrm[3];
      area_vector(&tri[9 * std::size_t(order[k])], nrm);
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) nd.moment[3 * i + j] += nrm[i] * (centroid[3 * std::size_t(order[k]) + j] - nd.centre[j]);
    }
    nodes_[id] = nd;
    return area;
  }
  // Median split of the triangle centroids along the longest axis; ties by
  // index, so the tree does not depend on the selection's order.
  int axis = 0;
  for (int d = 1; d < 3; ++d)
    if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
  const std::int32_t half = count / 2;
  std::nth_element(order.begin() + first, order.begin() + first + half, order.begin() + first + count,
                   [&](std::int32_t a, std::int32_t b) {
                     const double ca = centroid[3 * std::size_t(a) + axis], cb = centroid[3 * std::size_t(b) + axis];
                     return ca < cb || (ca == cb && a < b);
                   });
  nd.left = id + 1;
  nd.right = id + 1 + tree_size(half);
  double al = 0, ar = 0;
  if (count > kParallelBuild)
    tbb::parallel_invoke([&] { al = build(nd.left, first, half, tri, order, centroid); },
                         [&] { ar = build(nd.right, first + half, count - half, tri, order, centroid); });
  else {
    al = build(nd.left, first, half, tri, order, centroid);
    ar = build(nd.right, first + half, count - half, tri, order, centroid);
  }
  const Node& L = nodes_[nd.left];
  const Node& R = nodes_[nd.right];
  area = al + ar;
  for (int d = 0; d < 3; ++d) {
    nd.normal[d] = L.normal[d] + R.normal[d];
    nd.centre[d] = area > 0 ? (al * L.centre[d] + ar * R.centre[d]) / area : 0.5 * (lo[d] + hi[d]);
  }
  for (const Node* c : {&L, &R})
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) nd.moment[3 * i + j] += c->moment[3 * i + j] + c->normal[i] * (c->centre[j] - nd.centre[j]);
  nodes_[id] = nd;
  return area;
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
