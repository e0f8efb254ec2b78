#include "mesh/face_match.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>

namespace immerse {
namespace {

using Rec = KeyedFace;

}  // namespace

Index FaceMatch::find_unmatched(const Index* nodes, int n) const {
  const FaceKey k = make_face_key(nodes, n);
  const auto it = std::lower_bound(unmatched_key.begin(), unmatched_key.end(), k);
  return it != unmatched_key.end() && *it == k ? Index(it - unmatched_key.begin()) : -1;
}

namespace {

// Sorts recs and appends its groups to out: pairs to `pairs` (if kept), faces
// seen once to `once`, faces of more than two cells to `overused`.
void group_sorted(const std::vector<Rec>& recs, std::size_t b, std::size_t e, std::vector<Rec>& once,
                  std::vector<std::pair<CellFace, CellFace>>* pairs, std::vector<CellFace>& overused) {
  for (std::size_t i = b; i < e;) {
    std::size_t j = i + 1;
    while (j < e && recs[j].key == recs[i].key) ++j;
    if (j - i == 1)
      once.push_back(recs[i]);
    else if (j - i == 2) {
      if (pairs) pairs->push_back({recs[i].cf, recs[i + 1].cf});
    } else
      for (std::size_t k = i; k < j; ++k) overused.push_back(recs[k].cf);
    i = j;
  }
}

}  // namespace

FaceMatch match_faces(const Mesh& m, bool keep_pairs) {
  const Index nc = m.num_cells();
  // Two levels: most faces join two cells of the same input cell, and those
  // are matched within its group of cells (contiguous, cache-sized); only
  // what a group leaves single is matched globally. The records of a group
  // live in a reused scratch buffer, so the full face list is never stored.
  std::vector<Index> group{0};  // cell ranges, one per run of equal root
  for (Index c = 1; c < nc; ++c)
    if (m.root[c] != m.root[c - 1]) group.push_back(c);
  group.push_back(nc);
  // Chunks of whole groups, fixed by the mesh alone: the result does not
  // depend on the number of threads.
  std::vector<std::size_t> chunk{0};
  for (std::size_t g = 1, cells = 0; g < group.size(); ++g) {
    cells += std::size_t(group[g] - group[g - 1]);
    if (cells >= 8192 || g + 1 == group.size()) {
      chunk.push_back(g);
      cells = 0;
    }
  }
  const std::size_t nk = chunk.size() - 1;
  struct Out {
    std::vector<Rec> once;
    std::vector<std::pair<CellFace, CellFace>> pairs;
    std::vector<CellFace> over;
  };
  std::vector<Out> outs(nk);
  tbb::parallel_for(std::size_t(0), nk, [&](std::size_t k) {
    std::vector<Rec> recs;
    Index fn[4];
    for (std::size_t g = chunk[k]; g < chunk[k + 1]; ++g) {
      recs.clear();
      for (Index c = group[g]; c < group[g + 1]; ++c)
        for (int f = 0; f < shape(m.type[c]).faces; ++f) {
          const int n = face_nodes(m, c, f, fn);
          recs.push_back({make_face_key(fn, n), pack_cf(c, f)});
        }
      std::sort(recs.begin(), recs.end());
      group_sorted(recs, 0, recs.size(), outs[k].once, keep_pairs ? &outs[k].pairs : nullptr, outs[k].over);
    }
  });
  FaceMatch out;
  std::size_t total = 0;
  for (const Out& o : outs) total += o.once.size();
  std::vector<Rec> rest;
  rest.reserve(total);
  for (Out& o : outs) {
    rest.insert(rest.end(), o.once.begin(), o.once.end());
    if (keep_pairs) out.pairs.insert(out.pairs.end(), o.pairs.begin(), o.pairs.end());
    out.overused.insert(out.overused.end(), o.over.begin(), o.over.end());
    o = Out{};
  }
  tbb::parallel_sort(rest.begin(), rest.end());
  std::vector<Rec> single;
  group_sorted(rest, 0, rest.size(), single, keep_pairs ? &out.pairs : nullptr, out.overused);
  rest = {};
  out.unmatched_key.reserve(single.size());
  out.unmatched.reserve(single.size());
  std::vector<std::pair<CellFace, Index>> order(single.size());
  for (std::size_t i = 0; i < single.size(); ++i) {
    out.unmatched_key.push_back(single[i].key);
    out.unmatched.push_back(single[i].cf);
    order[i] = {single[i].cf, Index(i)};
  }
  tbb::parallel_sort(order.begin(), order.end());
  out.by_cell.resize(order.size());
  for (std::size_t i = 0; i < order.size(); ++i) out.by_cell[i] = order[i].second;
  if (keep_pairs) std::sort(out.pairs.begin(), out.pairs.end());
  return out;
}

}  // namespace immerse
