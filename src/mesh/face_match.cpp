#include "mesh/face_match.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>

namespace immerse {
namespace {

struct Rec {
  FaceKey key;
  CellFace cf;
  bool operator<(const Rec& o) const { return key != o.key ? key < o.key : cf < o.cf; }
};

}  // namespace

Index FaceMatch::find_unmatched(const Index* nodes, int n) const {
  const FaceKey k = make_face_key(nodes, n);
  const auto it = std::lower_bound(unmatched_key.begin(), unmatched_key.end(), k);
  return it != unmatched_key.end() && *it == k ? Index(it - unmatched_key.begin()) : -1;
}

FaceMatch match_faces(const Mesh& m, bool keep_pairs) {
  const Index nc = m.num_cells();
  std::vector<Index> start(nc + 1, 0);
  for (Index c = 0; c < nc; ++c) start[c + 1] = start[c] + shape(m.type[c]).faces;
  std::vector<Rec> recs(start[nc]);
  tbb::parallel_for(tbb::blocked_range<Index>(0, nc), [&](const tbb::blocked_range<Index>& r) {
    Index fn[4];
    for (Index c = r.begin(); c < r.end(); ++c) {
      const int nf = shape(m.type[c]).faces;
      for (int f = 0; f < nf; ++f) {
        const int n = face_nodes(m, c, f, fn);
        recs[start[c] + f] = {make_face_key(fn, n), pack_cf(c, f)};
      }
    }
  });
  tbb::parallel_sort(recs.begin(), recs.end());

  FaceMatch out;
  for (std::size_t i = 0; i < recs.size();) {
    std::size_t j = i + 1;
    while (j < recs.size() && recs[j].key == recs[i].key) ++j;
    if (j - i == 1) {
      out.unmatched_key.push_back(recs[i].key);
      out.unmatched.push_back(recs[i].cf);
    } else if (j - i == 2) {
      if (keep_pairs) out.pairs.push_back({recs[i].cf, recs[i + 1].cf});
    } else {
      for (std::size_t k = i; k < j; ++k) out.overused.push_back(recs[k].cf);
    }
    i = j;
  }
  if (keep_pairs) std::sort(out.pairs.begin(), out.pairs.end());
  return out;
}

}  // namespace immerse
