// The shape both triangle trees share (the winding number's and the
// distance's): median splits of the triangle centroids along the longest
// axis of their box, down to leaves of at most `leaf` triangles, nodes in
// pre-order. With median splits each subtree's size, so its place in the
// node array, is known before it is built, and subtrees build in parallel.
#pragma once
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>

#include <algorithm>
#include <cfloat>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/default_init.hpp"

namespace immerse {

// Nodes of the tree over `count` triangles.
inline std::int32_t median_tree_size(std::int32_t count, std::int32_t leaf) {
  return count <= leaf ? 1 : 1 + median_tree_size(count / 2, leaf) + median_tree_size(count - count / 2, leaf);
}

struct TreeItem {
  double c[3];      // centroid (any fixed multiple of it: only the order counts)
  std::int32_t id;  // the triangle
};

// Puts the items of [it, it + count) that come first by (c[axis], id) in
// [it, it + half), the rest after, as std::nth_element at it + half does;
// lo and hi must be the least and greatest c[axis] of the items. A node's
// keys go into bins over that range first: a bin is a monotone function of
// the key, so the bins below the one holding the median hold only items
// before it; a partition puts them first, a second one the median's bin
// next, and nth_element orders that bin alone. The split is the same set
// whichever way it is made, so the trees hold the same triangles in each
// node; only the order within a node may differ from nth_element's.
// (nth_element over all of them was 40 % of the distance tree's build; so
// `BM_index_build` takes 83-85 against 96-99 ms for the paper's cylinder,
// 189-192 against 219-231 ms for the 1-million-triangle one, four
// alternated runs; with bins only from 4,096 items, a third of that gain.)
inline void select_median(TreeItem* it, std::int32_t count, std::int32_t half, int axis, double lo, double hi) {
  // The three passes must bin each key alike: no wider evaluation.
  static_assert(FLT_EVAL_METHOD == 0, "doubles evaluated as doubles");
  auto less = [axis](const TreeItem& a, const TreeItem& b) {
    return a.c[axis] < b.c[axis] || (a.c[axis] == b.c[axis] && a.id < b.id);
  };
  constexpr int kMaxBins = 1024;
  constexpr std::int32_t kBinned = 128;  // smaller nodes: nth_element alone
  const int bins = int(std::min<std::int32_t>(kMaxBins, count / 4));  // some 4 items a bin
  // No bins for a range of zero, one whose width overflows, or one so
  // narrow that the scale would.
  const double width = hi - lo;
  if (count < kBinned || !(width > 0) || !(width < INFINITY) || !(bins / width < INFINITY)) {
    std::nth_element(it, it + half, it + count, less);
    return;
  }
  const double scale = bins / width;
  // In [0, bins - 1] whatever the key (a NaN goes to bin 0), so that no
  // key can index outside the counts.
  auto bin = [&](const TreeItem& t) {
    const double v = (t.c[axis] - lo) * scale;
    return v > 0 ? (v < bins - 1 ? int(v) : bins - 1) : 0;
  };
  std::int32_t in[kMaxBins];
  std::fill_n(in, bins, 0);
  for (std::int32_t k = 0; k < count; ++k) ++in[bin(it[k])];
  int b = 0;
  std::int32_t before = 0;  // items in the bins below b
  while (before + in[b] <= half) before += in[b++];
  TreeItem* const mid = std::partition(it, it + count, [&](const TreeItem& t) { return bin(t) < b; });
  TreeItem* const end = std::partition(mid, it + count, [&](const TreeItem& t) { return bin(t) == b; });
  std::nth_element(mid, it + half, end, less);
}

// Orders `items` by the tree and calls, children before parents,
// leaf(node, first, count) and inner(node, first, count, left, right, lo, hi)
// (lo, hi: the box of the node's centroids), for the node over items
// [first, first + count). Ties are broken by id, so the tree depends on the
// triangles alone.
template <class Leaf, class Inner>
void build_median_tree(FillLater<TreeItem>& items, std::int32_t leaf_size, Leaf&& leaf, Inner&& inner) {
  constexpr std::int32_t kParallel = 1 << 14;  // larger subtrees are tasks of their own
  auto rec = [&](auto&& self, std::int32_t id, std::int32_t first, std::int32_t count) -> void {
    if (count <= leaf_size) {
      leaf(id, first, count);
      return;
    }
    double lo[3] = {INFINITY, INFINITY, INFINITY}, hi[3] = {-INFINITY, -INFINITY, -INFINITY};
    for (std::int32_t k = first; k < first + count; ++k)
      for (int d = 0; d < 3; ++d) {
        lo[d] = std::min(lo[d], items[k].c[d]);
        hi[d] = std::max(hi[d], items[k].c[d]);
      }
    int axis = 0;
    for (int d = 1; d < 3; ++d)
      if (hi[d] - lo[d] > hi[axis] - lo[axis]) axis = d;
    const std::int32_t half = count / 2;
    select_median(items.data() + first, count, half, axis, lo[axis], hi[axis]);
    const std::int32_t left = id + 1, right = id + 1 + median_tree_size(half, leaf_size);
    if (count > kParallel)
      tbb::parallel_invoke([&] { self(self, left, first, half); }, [&] { self(self, right, first + half, count - half); });
    else {
      self(self, left, first, half);
      self(self, right, first + half, count - half);
    }
    inner(id, first, count, left, right, lo, hi);
  };
  if (!items.empty()) rec(rec, 0, 0, std::int32_t(items.size()));
}

// The items of n triangles, triangle(i) giving triangle i's 9 coordinates:
// centroid sums, ids.
template <class Triangle>
FillLater<TreeItem> tree_items(std::int32_t n, const Triangle& triangle) {
  FillLater<TreeItem> items(n);
  tbb::parallel_for(std::int32_t(0), n, [&](std::int32_t i) {
    const auto t = triangle(i);  // 9 coordinates: a pointer to them, or an array
    for (int d = 0; d < 3; ++d) items[i].c[d] = t[d] + t[3 + d] + t[6 + d];
    items[i].id = i;
  });
  return items;
}
inline FillLater<TreeItem> tree_items(const FillLater<double>& tri) {
  return tree_items(std::int32_t(tri.size() / 9), [&](std::int32_t i) { return &tri[9 * std::size_t(i)]; });
}

}  // namespace immerse
