#include "mesh/face_match.hpp"

#include "mesh/face_key.hpp"

#include <tbb/parallel_for.h>
#include <tbb/parallel_sort.h>

#include <algorithm>
#include <array>

namespace immerse {
namespace {

struct Rec {
  std::uint64_t h;
  CellFace cf;
  bool operator<(const Rec& o) const { return h != o.h ? h < o.h : cf < o.cf; }
};

FaceKey sorted_key(const Mesh& m, CellFace cf) {
  Index fn[4];
  const int n = face_nodes(m, cf_cell(cf), cf_face(cf), fn);
  return make_face_key(fn, n);
}

}  // namespace

FaceMatch match_faces(const Mesh& m, bool keep_pairs) {
  const Index nc = m.num_cells();
  std::vector<Index> start(nc + 1, 0);
  for (Index c = 0; c < nc; ++c) start[c + 1] = start[c] + shape(m.type[c]).faces;
  std::vector<Rec> recs(start[nc]);
  tbb::parallel_for(tbb::blocked_range<Index>(0, nc), [&](const tbb::blocked_range<Index>& r) {
    for (Index c = r.begin(); c < r.end(); ++c) {
      const int nf = shape(m.type[c]).faces;
      for (int f = 0; f < nf; ++f) {
        const CellFace cf = pack_cf(c, f);
        recs[start[c] + f] = {face_key_hash(sorted_key(m, cf)), cf};
      }
    }
  });
  tbb::parallel_sort(recs.begin(), recs.end());

  FaceMatch out;
  // Within one hash run, group by the full key (runs are almost always <= 2).
  std::vector<std::pair<FaceKey, CellFace>> run;
  for (std::size_t i = 0; i < recs.size();) {
    std::size_t j = i + 1;
    while (j < recs.size() && recs[j].h == recs[i].h) ++j;
    if (j - i == 1) {
      out.unmatched.push_back(recs[i].cf);
    } else {
      run.clear();
      for (std::size_t k = i; k < j; ++k) run.push_back({sorted_key(m, recs[k].cf), recs[k].cf});
      std::sort(run.begin(), run.end());
      for (std::size_t a = 0; a < run.size();) {
        std::size_t b = a + 1;
        while (b < run.size() && run[b].first == run[a].first) ++b;
        if (b - a == 1)
          out.unmatched.push_back(run[a].second);
        else if (b - a == 2) {
          if (keep_pairs) out.pairs.push_back({run[a].second, run[a + 1].second});
        } else
          for (std::size_t k = a; k < b; ++k) out.overused.push_back(run[k].second);
        a = b;
      }
    }
    i = j;
  }
  std::sort(out.unmatched.begin(), out.unmatched.end());
  std::sort(out.pairs.begin(), out.pairs.end());
  return out;
}

}  // namespace immerse
