// The median split of the triangle trees (geometry/median_tree.hpp): the
// binned selection must split a node's items into the same two sets as
// std::nth_element under the same order, whatever the keys: spread, tied,
// all equal, clustered in one bin, far from the origin, at the ends of the
// doubles' range.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

#include "geometry/median_tree.hpp"

using namespace immerse;

namespace {

bool before(const TreeItem& a, const TreeItem& b, int axis) {
  return a.c[axis] < b.c[axis] || (a.c[axis] == b.c[axis] && a.id < b.id);
}

// Splits `items` with select_median and checks, against a full sort, that
// the first `half` are exactly the `half` first by (c[axis], id).
void check_split(std::vector<TreeItem> items, int axis, const char* what) {
  const std::int32_t count = std::int32_t(items.size()), half = count / 2;
  double lo = INFINITY, hi = -INFINITY;
  for (const TreeItem& t : items) {
    lo = std::min(lo, t.c[axis]);
    hi = std::max(hi, t.c[axis]);
  }
  std::vector<TreeItem> sorted = items;
  std::sort(sorted.begin(), sorted.end(), [axis](const TreeItem& a, const TreeItem& b) { return before(a, b, axis); });
  select_median(items.data(), count, half, axis, lo, hi);
  std::vector<std::int32_t> got, want;
  for (std::int32_t k = 0; k < half; ++k) {
    got.push_back(items[std::size_t(k)].id);
    want.push_back(sorted[std::size_t(k)].id);
  }
  std::sort(got.begin(), got.end());
  std::sort(want.begin(), want.end());
  EXPECT_EQ(got, want) << what << ", " << count << " items";
  // The item at the median is the median, as nth_element leaves it.
  EXPECT_EQ(items[std::size_t(half)].id, sorted[std::size_t(half)].id) << what;
  // Nothing lost or repeated.
  std::vector<std::int32_t> all;
  for (const TreeItem& t : items) all.push_back(t.id);
  std::sort(all.begin(), all.end());
  for (std::int32_t k = 0; k < count; ++k) ASSERT_EQ(all[std::size_t(k)], k) << what;
}

std::vector<TreeItem> make(std::int32_t n, std::mt19937& rng, auto&& key) {
  std::vector<TreeItem> items(static_cast<std::size_t>(n));
  for (std::int32_t k = 0; k < n; ++k) {
    items[std::size_t(k)] = {{key(rng, k), key(rng, k), key(rng, k)}, k};
  }
  std::shuffle(items.begin(), items.end(), rng);
  return items;
}

}  // namespace

TEST(MedianTree, TheBinnedSplitIsNthElementsSplit) {
  std::mt19937 rng(3);
  for (const std::int32_t n : {100, 127, 128, 129, 1000, 4095, 4096, 4097, 20001, 100000}) {
    for (int axis = 0; axis < 3; ++axis) {
      std::uniform_real_distribution<double> u(-1, 1);
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t) { return u(r); }), axis, "spread");
      // Few distinct keys: ties broken by id across the median's bin.
      std::uniform_int_distribution<int> few(0, 6);
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t) { return 0.25 * few(r); }), axis, "tied");
      // Every key the same: no range to bin.
      check_split(make(n, rng, [](std::mt19937&, std::int32_t) { return 7.0; }), axis, "equal");
      // All but two keys within one bin's width: the median's bin is nearly all of them.
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t k) {
                    return k == 0 ? -1.0 : k == 1 ? 1.0 : 1e-9 * u(r);
                  }),
                  axis, "clustered");
      // Far from the origin, keys a few ulps apart (1e6 - lo exact), and
      // spread about 1e16 (the differences rounded).
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t) {
                    return 1e6 + std::ldexp(double(few(r)), -33);
                  }),
                  axis, "far");
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t) { return 1e16 + 1e4 * u(r); }), axis, "far spread");
      // Ranges at the ends of the doubles: wide but finite (binned), wider
      // than a double holds (not binned), narrow with a huge scale
      // (binned), too narrow for a finite one (not binned).
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t) { return 8e307 * u(r); }), axis, "wide");
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t) { return 1e308 * u(r); }), axis, "too wide");
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t) { return 1e-300 * u(r); }), axis, "narrow");
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t) { return 1e-306 * u(r); }), axis, "too narrow");
      // Many keys at the range's top (the last bin's clamp), and both zeros
      // (equal keys, ordered by id).
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t k) { return k % 3 == 0 ? 1.0 : u(r); }), axis, "at top");
      check_split(make(n, rng, [&](std::mt19937& r, std::int32_t k) {
                    return k % 3 == 0 ? -0.0 : k % 3 == 1 ? 0.0 : u(r);
                  }),
                  axis, "zeros");
    }
  }
}
