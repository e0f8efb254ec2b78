// The midpoint maps (mesh/key_map.hpp) laid out by place: every key is found
// whatever the layout guessed, the smallest claimant owns its key, and a
// split whose cells share few keys (the layout's guess too small) still
// makes each shared node once.
#include <gtest/gtest.h>

#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <functional>
#include <map>
#include <random>
#include <set>

#include "mesh/key_map.hpp"
#include "io/mesh_input.hpp"
#include "refine/pipeline.hpp"
#include "refine/split.hpp"
#include "support/invariants.hpp"

using namespace immerse;

namespace {

// `n` distinct edge keys between nodes below `nodes`, in random order.
std::vector<std::uint64_t> random_keys(std::size_t n, Index nodes, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_int_distribution<Index> id(0, nodes - 1);
  std::set<std::uint64_t> seen;
  std::vector<std::uint64_t> keys;
  while (keys.size() < n) {
    const Index a = id(rng), b = id(rng);
    if (a != b && seen.insert(edge_key(a, b)).second) keys.push_back(edge_key(a, b));
  }
  return keys;
}

std::vector<std::uint32_t> claims_by_bucket(const std::vector<std::uint64_t>& keys, Index nodes, int repeats) {
  std::vector<std::uint32_t> c(KeyMap::buckets_for(nodes), 0);
  for (std::uint64_t k : keys) c[KeyMap::bucket(k)] += repeats;
  return c;
}

// Claims every key `repeats` times with distinct tags, in a shuffled order,
// then checks that each key's owner is its smallest tag.
void claim_all(KeyMap& map, const std::vector<std::uint64_t>& keys, int repeats, unsigned seed) {
  std::vector<std::pair<std::uint64_t, std::int64_t>> claims;
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (int r = 0; r < repeats; ++r) claims.push_back({keys[i], std::int64_t(1000 * i + 7 * r + 3)});
  std::shuffle(claims.begin(), claims.end(), std::mt19937_64(seed));
  map.reserve(map.size() + keys.size(), map.size() + claims.size());
  std::size_t added = 0;
  std::vector<std::size_t> slot(claims.size());
  for (std::size_t i = 0; i < claims.size(); ++i) slot[i] = map.claim(claims[i].first, claims[i].second, added);
  map.claimed(added);
  EXPECT_EQ(added, keys.size());
  for (std::size_t i = 0; i < claims.size(); ++i) {
    const std::size_t k = std::size_t(claims[i].second / 1000);
    ASSERT_EQ(map.owner_at(slot[i]), std::int64_t(1000 * k + 3)) << "key " << k;
  }
  for (std::size_t i = 0; i < claims.size(); ++i)
    if (map.owner_at(slot[i]) == claims[i].second) map.set_at(slot[i], Index(claims[i].second / 1000));
}

void expect_all_found(const KeyMap& map, const std::vector<std::uint64_t>& keys, Index offset) {
  for (std::size_t i = 0; i < keys.size(); ++i) ASSERT_EQ(map.find(keys[i]), Index(i) + offset) << "key " << i;
}

}  // namespace

TEST(KeyMap, LayoutKeepsEveryKeyAndTheSmallestClaimant) {
  const Index nodes = 20000;
  const std::vector<std::uint64_t> keys = random_keys(30000, nodes, 1);
  const std::vector<std::uint64_t> first(keys.begin(), keys.begin() + 10000), later(keys.begin() + 10000, keys.end());
  KeyMap map;
  claim_all(map, first, 3, 2);  // no layout yet: hashed over the whole table
  expect_all_found(map, first, 0);
  // Laid out for the later keys: the ones held move, and stay found.
  map.lay_out(claims_by_bucket(later, nodes, 3), 0.6, 1.3);
  expect_all_found(map, first, 0);
  claim_all(map, later, 3, 3);
  expect_all_found(map, first, 0);
  expect_all_found(map, later, 0);
  EXPECT_EQ(map.size(), keys.size());
  // Keys never claimed are absent, within the buckets and beyond them.
  for (std::uint64_t k : random_keys(2000, 4 * nodes, 4))
    if (std::find(keys.begin(), keys.end(), k) == keys.end()) ASSERT_EQ(map.find(k), -1);
}

TEST(KeyMap, RegionsThatOverflowSendTheirKeysElsewhere) {
  // The layout is told of one claim a bucket where each gets dozens of keys,
  // all in a few buckets: its regions overflow at once. Every key must still
  // be inserted once and found, before and after reserve() scales the
  // layout, and the table must not fill.
  const Index nodes = 4000;
  std::vector<std::uint64_t> keys;
  for (Index a = 0; a < 200; ++a)
    for (Index b = a + 1; b < a + 120 && b < nodes; ++b) keys.push_back(edge_key(a, b));
  std::vector<std::uint32_t> told(KeyMap::buckets_for(nodes), 1);
  KeyMap map;
  map.lay_out(told, 1.0, 1.3);
  ASSERT_LT(map.capacity(), keys.size());  // the guess is far too small
  claim_all(map, keys, 2, 5);
  EXPECT_GT(map.capacity(), keys.size());
  expect_all_found(map, keys, 0);
  map.reserve(0, 4 * keys.size());
  expect_all_found(map, keys, 0);
  EXPECT_EQ(map.size(), keys.size());
}

TEST(KeyMap, SparseSplitsMakeEachSharedNodeOnce) {
  // Every third cell of a box, then every cell of the result: the first pass
  // shares few keys between its cells, so the layout's guess is too small
  // and the rounds grow it; the second lays out the keys held from the
  // first. Each node must still be made once (as many nodes as distinct
  // points) and the mesh closed with its interfaces.
  CartesianSpec s{{0, 0, 0}, {1, 1, 1}, {12, 12, 12}};
  Mesh m = make_cartesian(s);
  Midpoints mids;
  std::vector<std::uint8_t> flag(m.num_cells(), 0);
  for (std::size_t c = 0; c < flag.size(); c += 3) flag[c] = 1;
  m = split_cells(std::move(m), flag, mids);
  m = split_cells(std::move(m), std::vector<std::uint8_t>(m.num_cells(), 1), mids);
  std::set<std::array<double, 3>> points;
  for (Index n = 0; n < m.num_nodes(); ++n) points.insert({m.xyz[3 * n], m.xyz[3 * n + 1], m.xyz[3 * n + 2]});
  EXPECT_EQ(Index(points.size()), m.num_nodes());
  const Interfaces ifs = build_interfaces(m, mids, false);
  EXPECT_GT(ifs.quad4quad.size(), 0u);
  EXPECT_EQ(test::check_mesh(m, ifs), std::vector<std::string>{});
}

TEST(KeyMap, KeysPutAlikeByManyHoldTheirValueAndADifferentOneIsTold) {
  // Hanging nodes named by several interface rows (midpoints_of_masters):
  // every key put three times from all threads, in shuffled order, is held
  // once with its value; a second value for a key is refused, and the first
  // stays.
  const std::vector<std::uint64_t> keys = random_keys(20000, 15000, 6);
  std::vector<std::size_t> order;
  for (std::size_t i = 0; i < keys.size(); ++i)
    for (int r = 0; r < 3; ++r) order.push_back(i);
  std::shuffle(order.begin(), order.end(), std::mt19937_64(7));
  KeyMap map;
  map.reserve(keys.size(), order.size());
  const std::size_t added = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, order.size(), 256), std::size_t(0),
      [&](const tbb::blocked_range<std::size_t>& r, std::size_t added) {
        for (std::size_t j = r.begin(); j < r.end(); ++j)
          EXPECT_TRUE(map.put_same(keys[order[j]], Index(order[j]) + 5, added));
        return added;
      },
      std::plus<std::size_t>());
  map.claimed(added);
  EXPECT_EQ(map.size(), keys.size());
  expect_all_found(map, keys, 5);
  std::size_t more = 0;
  EXPECT_FALSE(map.put_same(keys[17], 3, more));
  EXPECT_EQ(more, 0u);
  EXPECT_EQ(map.find(keys[17]), 17 + 5);
}
