#include "geometry/distance_tree.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>
#include <xmmintrin.h>

#include <algorithm>
#include <cfloat>
#include <cstring>

#include "core/error.hpp"
#include "geometry/median_tree.hpp"
#include "geometry/point_hash.hpp"

namespace immerse {
namespace {

// Eight, not four: median splits halve the count, so the leaves hold 4-8
// triangles instead of 2-4, and the tree has half the nodes and quads: 15 MB
// less for the suite's 440,856-triangle cylinder (the re-mesh's peak 270 ->
// 256 MB), and the index built faster. The re-mesh's and the
// 1-million-triangle mask's distances took the same time either way (the
// walk's extra triangle tests replace a level of nodes).
constexpr std::int32_t kLeafSize = 8;
static_assert(kLeafSize <= UINT16_MAX, "a leaf's count is 16 bits");
double dot(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }


// Squared distance from p to the box (0 inside), without branches: which
// side of a box a query lies on is a coin toss near the surface.
double box_d2(const float* lo, const float* hi, const double* p) {
  double s = 0;
  for (int d = 0; d < 3; ++d) {
    const double below = double(lo[d]) - p[d], above = p[d] - double(hi[d]);
    const double e = std::max(std::max(below, above), 0.0);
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

// Patches of more triangles are seldom flat, and the bound's build scans
// every corner of a node: it stops here.
constexpr std::int32_t kMaxFlat = 256;

// A node of the binary tree, while the quads are made from it (the walks
// read the quads alone).
struct Node {
  float lo[3], hi[3];  // box, rounded outwards
  float c[3], n[3], t, r;  // the flat-patch bound (DistanceTree::Quad)
  std::int32_t first;  // internal: right child (left is the next node); leaf: first triangle
  std::uint16_t count;  // triangles of a leaf, 0 for an internal node
  bool flat;  // the flat-patch bound is worth its cost (the slab thinner than the radius)
};

}  // namespace

// Chunk by chunk of the leaf order (fixed chunks: the numbering does not
// depend on the threads), each with its own cache of the vertices it made
// last, direct-mapped by a hash of the coordinates' bits: a corner whose
// coordinates are bit for bit those of the cached vertex is that vertex;
// any other makes a new one (a miss costs bytes, never exactness). The
// cache holds the last leaves' vertices, where a leaf-ordered surface meets
// its next triangles' corners again: 4,096 places found all but 2 % of
// the shared corners on the suite's cylinder. A first pass numbers each
// chunk's vertices from 0 in the order they first appear; the second, once
// the chunks' counts give their first numbers, copies each vertex from its
// first corner. (Vertices gathered in arrays per chunk put 85 MB on the
// heap, in huge pages, for the 1-million-triangle body.)
template <class Tri>
void DistanceTree::weld(std::size_t n, const Tri& tri) {
  constexpr std::size_t kChunk = std::size_t(1) << 15;  // triangles
  constexpr std::uint64_t kCache = 4096;
  const std::size_t nchunks = (n + kChunk - 1) / kChunk;
  auto corner = [&](std::size_t r) { return tri(std::int32_t(r / 3)) + 3 * (r % 3); };
  // The surface's order is not the leaves': triangle k's lines are fetched
  // while the ones before it are read.
  auto fetch = [&](std::size_t k) {
    const char* a = reinterpret_cast<const char*>(tri(std::int32_t(k)));
    __builtin_prefetch(a);
    __builtin_prefetch(a + 64);
  };
  constexpr std::size_t kAhead = 16;
  corner_.resize(3 * n);
  std::vector<std::size_t> base(nchunks + 1, 0);
  tbb::parallel_for(std::size_t(0), nchunks, [&](std::size_t ch) {
    std::size_t cache[kCache];  // a vertex's first corner, 3 * n for none
    std::fill_n(cache, kCache, 3 * n);
    const std::size_t k0 = ch * kChunk, k1 = std::min(n, k0 + kChunk);
    std::int32_t made = 0;
    for (std::size_t k = k0; k < k1; ++k) {
      if (k + kAhead < k1) fetch(k + kAhead);
      for (std::size_t r = 3 * k; r < 3 * k + 3; ++r) {
        const double* x = corner(r);
        std::size_t& first = cache[point_hash(x) & (kCache - 1)];
        if (first < 3 * n && std::memcmp(corner(first), x, 3 * sizeof(double)) == 0) {
          corner_[r] = corner_[first];
        } else {
          first = r;
          corner_[r] = made++;
        }
      }
    }
    base[ch + 1] = std::size_t(made);
  });
  for (std::size_t ch = 0; ch < nchunks; ++ch) base[ch + 1] += base[ch];
  if (base[nchunks] > std::size_t(INT32_MAX)) throw InternalError("more than 2^31 vertices in a body's tree");
  xyz_.resize(3 * base[nchunks]);
  tbb::parallel_for(std::size_t(0), nchunks, [&](std::size_t ch) {
    const std::size_t k0 = ch * kChunk, k1 = std::min(n, k0 + kChunk);
    std::int32_t next = 0;  // a corner numbered `next` is its vertex's first
    for (std::size_t k = k0; k < k1; ++k) {
      if (k + kAhead < k1) fetch(k + kAhead);
      for (std::size_t r = 3 * k; r < 3 * k + 3; ++r) {
        if (corner_[r] == next) {
          std::copy_n(corner(r), 3, &xyz_[3 * (base[ch] + std::size_t(next))]);
          ++next;
        }
        corner_[r] += std::int32_t(base[ch]);
      }
    }
  });
}

DistanceTree::DistanceTree(const Surface& s) {
  static_assert(sizeof(Quad) == 256, "a quad is four cache lines");
  static_assert(kLeafSize <= UINT8_MAX, "a place's count is 8 bits");
  FillLater<TreeItem> items = tree_items(s.tri);
  const std::int32_t n = std::int32_t(items.size());
  if (n == 0) return;
  FillLater<Node> nodes(std::size_t(median_tree_size(n, kLeafSize)));  // every node is written by the build
  // Triangle k in leaf order, once the build has put it there: the items
  // are the leaf order (no copy of the triangles is made: the 1-million-
  // triangle body's index peaked at 69 MB more with one).
  auto tri = [&](std::int32_t k) { return &s.tri[9 * std::size_t(items[k].id)]; };
  // The flat-patch bound of a node over triangles [first, first + count) of
  // tri (already in leaf order: children are built before parents): its
  // normal and centre here, its slab and radius once the tree is built.
  std::vector<std::pair<std::int32_t, std::int32_t>> span(nodes.size(), {0, 0});
  auto flat_bound = [&](Node& nd, std::int32_t first, std::int32_t count) {
    nd.flat = false;
    if (count > kMaxFlat) return;
    double a[3] = {0, 0, 0};
    for (std::int32_t k = first; k < first + count; ++k) {
      const double* t = tri(k);
      const double u[3] = {t[3] - t[0], t[4] - t[1], t[5] - t[2]}, v[3] = {t[6] - t[0], t[7] - t[1], t[8] - t[2]};
      a[0] += u[1] * v[2] - u[2] * v[1];
      a[1] += u[2] * v[0] - u[0] * v[2];
      a[2] += u[0] * v[1] - u[1] * v[0];
    }
    const double len = std::sqrt(dot(a, a));
    if (!(len > 0)) return;
    // n and c in floats first; the slab and radius are measured with those
    // very values (as the query will use them). A float n is not of unit
    // length: the query's lower bound allows for that.
    double n[3], c[3];
    for (int d = 0; d < 3; ++d) {
      nd.n[d] = float(a[d] / len);
      n[d] = nd.n[d];
      c[d] = 0.5 * (double(nd.lo[d]) + double(nd.hi[d]));
    }
    // The query's allowance for |n| != 1 is 1e-6; a sum of area vectors
    // that underflowed (edges below 1e-77) could be further off.
    if (!(std::fabs(dot(n, n) - 1) < 1e-6)) return;
    // The slab's extent along n, to centre c on its mid-plane.
    double lo = INFINITY, hi = -INFINITY;
    for (std::int32_t k = first; k < first + count; ++k)
      for (int v = 0; v < 3; ++v) {
        const double* x = tri(k) + 3 * v;
        const double q[3] = {x[0] - c[0], x[1] - c[1], x[2] - c[2]};
        lo = std::min(lo, dot(n, q));
        hi = std::max(hi, dot(n, q));
      }
    for (int d = 0; d < 3; ++d) nd.c[d] = float(c[d] + 0.5 * (lo + hi) * n[d]);
    span[&nd - nodes.data()] = {first, count};  // measured below, from the stored floats
  };
  build_median_tree(
      items, kLeafSize,
      [&](std::int32_t id, std::int32_t first, std::int32_t count) {
        Node& nd = nodes[id];
        double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
        for (std::int32_t k = first; k < first + count; ++k) {
          const double* t = tri(k);
          for (int v = 0; v < 3; ++v)
            for (int d = 0; d < 3; ++d) {
              lo[d] = std::min(lo[d], t[3 * v + d]);
              hi[d] = std::max(hi[d], t[3 * v + d]);
            }
        }
        for (int d = 0; d < 3; ++d) {
          nd.lo[d] = float_below(lo[d]);
          nd.hi[d] = float_above(hi[d]);
        }
        nd.first = first;
        nd.count = std::uint16_t(count);
        flat_bound(nd, first, count);
      },
      [&](std::int32_t id, std::int32_t first, std::int32_t count, std::int32_t left, std::int32_t right, const double*,
          const double*) {
        Node& nd = nodes[id];
        for (int d = 0; d < 3; ++d) {
          nd.lo[d] = std::min(nodes[left].lo[d], nodes[right].lo[d]);
          nd.hi[d] = std::max(nodes[left].hi[d], nodes[right].hi[d]);
        }
        nd.first = right;
        nd.count = 0;
        flat_bound(nd, first, count);
      });
  // The slab and radius of each candidate node, measured with the floats
  // the query will read (copied bit for bit into the quads), not with the
  // doubles they were rounded from: the lower bound holds only for the very
  // n and c it uses.
  tbb::parallel_for(std::size_t(0), nodes.size(), [&](std::size_t id) {
    const auto [first, count] = span[id];
    if (count == 0) return;
    Node& nd = nodes[id];
    const double n[3] = {nd.n[0], nd.n[1], nd.n[2]}, c[3] = {nd.c[0], nd.c[1], nd.c[2]};
    double t = 0, r = 0, cmax = 0;
    for (int d = 0; d < 3; ++d) cmax = std::max(cmax, std::fabs(c[d]));
    for (std::int32_t k = first; k < first + count; ++k)
      for (int v = 0; v < 3; ++v) {
        const double* y = tri(k) + 3 * v;
        const double q[3] = {y[0] - c[0], y[1] - c[1], y[2] - c[2]};
        t = std::max(t, std::fabs(dot(n, q)));
        const double x[3] = {n[1] * q[2] - n[2] * q[1], n[2] * q[0] - n[0] * q[2], n[0] * q[1] - n[1] * q[0]};
        r = std::max(r, std::sqrt(dot(x, x)));
      }
    // Widened past the rounding of these sums: the bound must stay below
    // every true distance.
    const double margin = 1e-12 * (r + t + cmax);
    nd.t = float_above(t + margin);
    nd.r = float_above(r + margin);
    nd.flat = 2 * nd.t < nd.r;
  });
  // The quads, for the root and every inner node two levels below one.
  std::vector<std::int32_t> quad_of(nodes.size(), -1), todo{0}, order;
  while (!todo.empty()) {
    const std::int32_t x = todo.back();
    todo.pop_back();
    if (nodes[x].count > 0) continue;
    quad_of[x] = std::int32_t(order.size());
    order.push_back(x);
    for (const std::int32_t c : {x + 1, nodes[x].first}) {
      if (nodes[c].count > 0) continue;
      todo.push_back(c + 1);
      todo.push_back(nodes[c].first);
    }
  }
  quads_.resize(order.size());
  tbb::parallel_for(std::size_t(0), order.size(), [&](std::size_t q) {
    const std::int32_t x = order[q];
    std::int32_t node[4];
    int k = 0;
    for (const std::int32_t c : {x + 1, nodes[x].first}) {
      if (nodes[c].count > 0) {
        node[k++] = c;
      } else {
        node[k++] = c + 1;
        node[k++] = nodes[c].first;
      }
    }
    for (; k < 4; ++k) node[k] = -1;
    Quad& qd = quads_[q];
    for (k = 0; k < 4; ++k) {
      const Node* nd = node[k] >= 0 ? &nodes[node[k]] : nullptr;
      const bool flat = nd && nd->flat;
      for (int d = 0; d < 3; ++d) {
        qd.lo[d][k] = nd ? nd->lo[d] : INFINITY;
        qd.hi[d][k] = nd ? nd->hi[d] : -INFINITY;
        qd.c[d][k] = flat ? nd->c[d] : 0.0f;
        qd.n[d][k] = flat ? nd->n[d] : 0.0f;
      }
      qd.t[k] = flat ? nd->t : INFINITY;
      qd.r[k] = flat ? nd->r : 0.0f;
      qd.ref[k] = !nd ? -1 : nd->count > 0 ? nd->first : quad_of[node[k]];
      qd.count[k] = nd ? std::uint8_t(nd->count) : 0;
    }
  });
  for (int d = 0; d < 3; ++d) {
    root_lo_[d] = nodes[0].lo[d];
    root_hi_[d] = nodes[0].hi[d];
  }
  // The binary tree is done with: its 25 bytes a triangle go back before
  // the weld.
  FillLater<Node>().swap(nodes);
  std::vector<std::pair<std::int32_t, std::int32_t>>().swap(span);
  std::vector<std::int32_t>().swap(quad_of);
  std::vector<std::int32_t>().swap(order);
  id_.resize(n);
  slot_.resize(n);
  tbb::parallel_for(std::int32_t(0), n, [&](std::int32_t k) {
    id_[k] = items[k].id;
    slot_[items[k].id] = k;
  });
  longest_edge_ = tbb::parallel_reduce(
      tbb::blocked_range<std::int32_t>(0, n), 0.0,
      [&](const tbb::blocked_range<std::int32_t>& r, double l) {
        for (std::int32_t t = r.begin(); t < r.end(); ++t)
          for (int e = 0; e < 3; ++e) {
            const double* a = tri(t) + 3 * e;
            const double* b = tri(t) + 3 * ((e + 1) % 3);
            l = std::max(l, std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) +
                                      (a[2] - b[2]) * (a[2] - b[2])));
          }
        return l;
      },
      [](double a, double b) { return std::max(a, b); });
  weld(std::size_t(n), tri);
}

// The flat patch's bound (a place whose t is finite; the box's bound is apart): a
// point of the patch lies in the slab and within r of the axis, so its
// distance from p is at least the gaps to the slab and to the cylinder,
// combined as legs of a right angle. The gaps are computed from p - c,
// lowered by a bound on their rounding, and the sum by (1 - 1e-6) for a
// float normal up to 1e-7 off unit length (the slab and radius were
// measured with it, so the bound scales with its length squared).
double DistanceTree::flat_d2(const Quad& qd, int k, const double p[3]) {
  const double c[3] = {qd.c[0][k], qd.c[1][k], qd.c[2][k]}, n[3] = {qd.n[0][k], qd.n[1][k], qd.n[2][k]};
  const double q[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
  const double s = std::fabs(dot(n, q));
  const double x[3] = {n[1] * q[2] - n[2] * q[1], n[2] * q[0] - n[0] * q[2], n[0] * q[1] - n[1] * q[0]};
  const double l2 = dot(x, x);
  const double scale = std::max({std::fabs(p[0]), std::fabs(p[1]), std::fabs(p[2]), std::fabs(c[0]),
                                 std::fabs(c[1]), std::fabs(c[2])});
  // Within the cylinder (most places a walk reaches lie over the point's
  // foot) the lateral gap is 0: no square root. The margin then takes r
  // for l, at least l: the bound only gets lower.
  const double r = qd.r[k];
  double lat = 0, l = r;
  if (!(l2 <= r * r)) {
    l = std::sqrt(l2);
    lat = l - r;
  }
  const double m = 1e-14 * (scale + s + l);
  const double h = std::max(0.0, s - double(qd.t[k]) - m);
  lat = std::max(0.0, lat - m);
  return (1 - 1e-6) * (h * h + lat * lat);
}

namespace {

// A query point between floats, for the lower bounds on its squared
// distances to four boxes at once: a gap lo - p is at least lo - float_above(p), a
// float difference, square and sum each come within 2^-24 of their value,
// so the float sum lowered by 2^-21 stays below the distance to the box;
// lowered by 2^-147 as well, past the absolute rounding of squares that
// fall among the subnormals. A used place whose bound overflows to infinity
// (gaps beyond 1.8e19) is given FLT_MAX, below its true distance; unused
// places stay infinite.
struct QuadPoint {
  __m128 lo[3], hi[3];
  explicit QuadPoint(const double p[3]) {
    for (int d = 0; d < 3; ++d) {
      lo[d] = _mm_set1_ps(float_below(p[d]));
      hi[d] = _mm_set1_ps(float_above(p[d]));
    }
  }
  void bounds(const float (&blo)[3][4], const float (&bhi)[3][4], float out[4]) const {
    const __m128 zero = _mm_setzero_ps();
    __m128 s = zero;
    for (int d = 0; d < 3; ++d) {
      const __m128 g =
          _mm_max_ps(_mm_max_ps(_mm_sub_ps(_mm_load_ps(blo[d]), hi[d]), _mm_sub_ps(lo[d], _mm_load_ps(bhi[d]))), zero);
      s = _mm_add_ps(s, _mm_mul_ps(g, g));
    }
    const __m128 lowered = _mm_max_ps(_mm_sub_ps(_mm_mul_ps(s, _mm_set1_ps(1.0f - 0x1p-21f)), _mm_set1_ps(0x1p-147f)), zero);
    _mm_storeu_ps(out, lowered);
  }
};

// A place's bound for the walk: FLT_MAX for a used place whose float bound
// overflowed (see QuadPoint), infinity for an unused one.
double place_d2(float bound, std::int32_t ref) {
  if (ref < 0) return INFINITY;
  return bound <= FLT_MAX ? double(bound) : double(FLT_MAX);
}

}  // namespace

void DistanceTree::quad_d2(const Quad& q, const double p[3], double out[4]) {
  float f[4];
  QuadPoint(p).bounds(q.lo, q.hi, f);
  for (int k = 0; k < 4; ++k) out[k] = place_d2(f[k], q.ref[k]);
}

DistanceTree::Nearest DistanceTree::nearest(const double p[3], double bound2) const {
  Nearest best;
  best.d2 = bound2;
  if (id_.empty() || !(box_d2(root_lo_, root_hi_, p) < bound2)) return best;
  auto leaf = [&](std::int32_t first, std::int32_t count) {
    for (std::int32_t k = first; k < first + count; ++k) {
      bool interior;
      double side = 0;
      double t[9];
      corners(k, t);
      const double d2 = point_triangle_d2(p, t, interior, side);
      if (d2 < best.d2 || (d2 == best.d2 && best.tri >= 0 && id_[k] < best.tri)) {
        best = {d2, id_[k], interior, side};
      }
    }
  };
  if (quads_.empty()) {  // the root is a leaf
    leaf(0, std::int32_t(id_.size()));
    return best;
  }
  struct Entry {
    std::int32_t quad, place;  // a place of a quad
    double d2;
  };
  Entry stack[kStack];
  int top = 0;
  const QuadPoint qp(p);
  // Pushes quad qi's places nearer than the bound, the nearest on top.
  auto expand = [&](std::int32_t qi) {
    const Quad& q = quads_[qi];
    // Its flat-patch bounds, read as its places are reached.
    _mm_prefetch(reinterpret_cast<const char*>(&q) + 128, _MM_HINT_T0);
    _mm_prefetch(reinterpret_cast<const char*>(&q) + 192, _MM_HINT_T0);
    alignas(16) float d4[4];
    qp.bounds(q.lo, q.hi, d4);
    // Nearer places on top of the stack, walked first: sorted in place
    // there (a copy from a local array compiled to a slow rep movs).
    Entry* in = stack + top;
    int m = 0;
    for (int k = 0; k < 4; ++k)
      if (const double d = place_d2(d4[k], q.ref[k]); d < best.d2) {
        // The walk waits on memory: an inner place's quad's boxes are
        // fetched while the nearer places are walked (a quarter faster
        // near a 1-million-triangle wall, bench/micro BM_distance). Leaves'
        // triangles fetched so measured slower: most pushed leaves are
        // pruned before they are reached.
        if (q.count[k] == 0) {
          _mm_prefetch(reinterpret_cast<const char*>(&quads_[q.ref[k]]), _MM_HINT_T0);
          _mm_prefetch(reinterpret_cast<const char*>(&quads_[q.ref[k]]) + 64, _MM_HINT_T0);
        }
        int j = m++;
        for (; j > 0 && in[j - 1].d2 < d; --j) in[j] = in[j - 1];
        in[j] = {qi, k, d};
      }
    top += m;
  };
  expand(0);
  while (top > 0) {
    const Entry e = stack[--top];
    if (!(e.d2 < best.d2)) continue;  // the bound shrank since it was pushed
    const Quad& q = quads_[e.quad];
    const int k = e.place;
    // The flat-patch bound when a place is reached, not when it is pushed:
    // by then the walk has been down the nearer side and the bound it must
    // beat is close. (At the push, on the way down to the first leaf, it
    // mostly prunes nothing: points near the surface paid 10-15 % for it.)
    if (q.t[k] < INFINITY && !(flat_d2(q, k, p) < best.d2)) continue;
    if (q.count[k] > 0)
      leaf(q.ref[k], q.count[k]);
    else
      expand(q.ref[k]);
  }
  return best;
}

}  // namespace immerse
