#include "geometry/distance_tree.hpp"

#include <algorithm>

#include "geometry/median_tree.hpp"

namespace immerse {
namespace {

constexpr std::int32_t kLeafSize = 4;
double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// Squared distance from p to the box (0 inside).
double box_d2(const double* lo, const double* hi, const double* p) {
  double s = 0;
  for (int d = 0; d < 3; ++d) {
    const double e = p[d] < lo[d] ? lo[d] - p[d] : (p[d] > hi[d] ? p[d] - hi[d] : 0.0);
    s += e * e;
  }
  return s;
}

// Squared distance from p to triangle t (9 doubles), by the Voronoi regions
// of its corners and edges (Ericson, Real-Time Collision Detection, 5.1.5).
// Inside the face the distance is taken along the normal, which keeps its
// precision when p is near the plane.
double point_triangle_d2(const double* p, const double* t, bool& interior, double& side) {
  const double* a = t;
  const double* b = t + 3;
  const double* c = t + 6;
  const double ab[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  const double ac[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  const double ap[3] = {p[0] - a[0], p[1] - a[1], p[2] - a[2]};
  interior = false;
  auto d2_to = [&](const double q[3]) {
    const double e[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
    return dot(e, e);
  };
  // On an edge from o, as (p - o) - s dir: rounding scales with the
  // triangle, not with the coordinates (a nearest point formed first would
  // carry an error of the coordinates' size).
  auto d2_on = [&](const double* po, const double* dir, double s) {
    const double e[3] = {po[0] - s * dir[0], po[1] - s * dir[1], po[2] - s * dir[2]};
    return dot(e, e);
  };
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0 && d2 <= 0) return d2_to(a);
  const double bp[3] = {p[0] - b[0], p[1] - b[1], p[2] - b[2]};
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0 && d4 <= d3) return d2_to(b);
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return d2_on(ap, ab, d1 / (d1 - d3));
  const double cp[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0 && d5 <= d6) return d2_to(c);
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return d2_on(ap, ac, d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && d4 - d3 >= 0 && d5 - d6 >= 0) {
    const double bc[3] = {c[0] - b[0], c[1] - b[1], c[2] - b[2]};
    return d2_on(bp, bc, (d4 - d3) / ((d4 - d3) + (d5 - d6)));
  }
  const double n[3] = {ab[1] * ac[2] - ab[2] * ac[1], ab[2] * ac[0] - ab[0] * ac[2], ab[0] * ac[1] - ab[1] * ac[0]};
  const double nn = dot(n, n);
  if (!(nn > 0)) return d2_to(a);  // degenerate (the reader skips zero-area triangles)
  interior = true;
  side = dot(n, ap);
  return side * side / nn;
}

}  // namespace

DistanceTree::DistanceTree(const Surface& s) {
  FillLater<TreeItem> items = tree_items(s.tri);
  const std::int32_t n = std::int32_t(items.size());
  if (n == 0) return;
  nodes_.resize(std::size_t(median_tree_size(n, kLeafSize)));
  tri_.resize(s.tri.size());
  build_median_tree(
      items, kLeafSize,
      [&](std::int32_t id, std::int32_t first, std::int32_t count) {
        Node& nd = nodes_[id];
        for (int d = 0; d < 3; ++d) {
          nd.lo[d] = INFINITY;
          nd.hi[d] = -INFINITY;
        }
        for (std::int32_t k = first; k < first + count; ++k) {
          const double* t = &s.tri[9 * std::size_t(items[k].id)];
          std::copy_n(t, 9, &tri_[9 * std::size_t(k)]);  // the triangles in leaf order
          for (int v = 0; v < 3; ++v)
            for (int d = 0; d < 3; ++d) {
              nd.lo[d] = std::min(nd.lo[d], t[3 * v + d]);
              nd.hi[d] = std::max(nd.hi[d], t[3 * v + d]);
            }
        }
        nd.first = first;
        nd.count = count;
      },
      [&](std::int32_t id, std::int32_t, std::int32_t, std::int32_t left, std::int32_t right, const double*,
          const double*) {
        Node& nd = nodes_[id];
        for (int d = 0; d < 3; ++d) {
          nd.lo[d] = std::min(nodes_[left].lo[d], nodes_[right].lo[d]);
          nd.hi[d] = std::max(nodes_[left].hi[d], nodes_[right].hi[d]);
        }
        nd.first = right;
        nd.count = 0;
      });
  id_.resize(n);
  for (std::int32_t k = 0; k < n; ++k) id_[k] = items[k].id;
  for (std::size_t k = 0; k < tri_.size(); k += 9)
    for (int e = 0; e < 3; ++e) {
      const double* a = &tri_[k + 3 * e];
      const double* b = &tri_[k + 3 * ((e + 1) % 3)];
      longest_edge_ = std::max(longest_edge_, std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                                        (a[2] - b[2]) * (a[2] - b[2])));
    }
}

DistanceTree::Nearest DistanceTree::nearest(const double p[3], double bound2) const {
  Nearest best;
  best.d2 = bound2;
  if (nodes_.empty() || !(box_d2(nodes_[0].lo, nodes_[0].hi, p) < bound2)) return best;
  struct Entry {
    std::int32_t id;
    double d2;
  };
  Entry stack[kStack];
  int top = 0;
  stack[top++] = {0, 0.0};
  while (top > 0) {
    const Entry e = stack[--top];
    if (!(e.d2 < best.d2)) continue;  // the bound shrank since it was pushed
    const Node& nd = nodes_[e.id];
    if (nd.count > 0) {
      for (std::int32_t k = nd.first; k < nd.first + nd.count; ++k) {
        bool interior;
        double side = 0;
        const double d2 = point_triangle_d2(p, &tri_[9 * std::size_t(k)], interior, side);
        if (d2 < best.d2 || (d2 == best.d2 && best.tri >= 0 && id_[k] < best.tri)) {
          best = {d2, id_[k], interior, side};
        }
      }
      continue;
    }
    const std::int32_t l = e.id + 1, r = nd.first;
    const double dl = box_d2(nodes_[l].lo, nodes_[l].hi, p), dr = box_d2(nodes_[r].lo, nodes_[r].hi, p);
    // Nearer child on top of the stack, walked first.
    const Entry near = dl <= dr ? Entry{l, dl} : Entry{r, dr}, far = dl <= dr ? Entry{r, dr} : Entry{l, dl};
    if (far.d2 < best.d2) stack[top++] = far;
    if (near.d2 < best.d2) stack[top++] = near;
  }
  return best;
}

}  // namespace immerse
