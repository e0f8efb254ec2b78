#include "support/invariants.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <set>

#include "mesh/measures.hpp"

namespace immerse::test {
namespace {

using Key = std::vector<Index>;

Key face_of(const Mesh& m, Index c, int f, std::vector<Index>* ordered = nullptr) {
  const FaceDef& fd = shape(m.type[c]).face[f];
  auto cn = m.cell_nodes(c);
  Key k;
  for (int i = 0; i < fd.n; ++i) k.push_back(cn[fd.v[i]]);
  if (ordered) *ordered = k;
  std::sort(k.begin(), k.end());
  return k;
}

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

}  // namespace

double total_volume(const Mesh& m) {
  double v = 0;
  for (Index c = 0; c < m.num_cells(); ++c) v += cell_volume(m, c);
  return v;
}

std::vector<std::pair<int, double>> boundary_area_by_tag(const Mesh& m) {
  std::map<int, double> a;
  for (std::size_t i = 0; i < m.boundary.size(); ++i) {
    std::vector<Index> nodes;
    face_of(m, m.boundary.cell[i], m.boundary.face[i], &nodes);
    a[m.boundary.tag[i]] += norm(face_area_vector(m, nodes.data(), int(nodes.size())));
  }
  return {a.begin(), a.end()};
}

std::vector<std::string> check_mesh(const Mesh& m, const Interfaces& ifs, CheckOptions o) {
  std::vector<std::string> bad;
  auto fail = [&](const std::string& s) {
    if (bad.size() < 20) bad.push_back(s);
  };
  const Index nc = m.num_cells();
  for (Index c = 0; c < nc; ++c)
    if (!(cell_volume(m, c) > 0)) fail("cell " + std::to_string(c) + " has volume <= 0");

  // role[(c,f)]: how many times the face is accounted for.
  std::map<std::pair<Index, int>, int> role;
  for (std::size_t i = 0; i < m.boundary.size(); ++i) ++role[{m.boundary.cell[i], m.boundary.face[i]}];

  // Interfaces. The conventions are written out again here on purpose:
  // the paper's Tri4Tri and Quad4Quad, and the in-plane Quad2Quad.
  struct Conv {
    const InterfaceTable* t;
    int n, k, ns;
    std::vector<std::vector<int>> slaves;  // 1-based node positions
    std::vector<std::array<int, 2>> mids;  // hanging node n+1+j = mid of these corners
    bool centre;                           // last node = centre of 4 corners
    bool rotated;                          // corners may start at face corner 1 or 2
  };
  const Conv convs[3] = {
      {&ifs.tri4tri, 3, 6, 4, {{1, 4, 6}, {4, 2, 5}, {6, 5, 3}, {4, 5, 6}}, {{1, 2}, {2, 3}, {1, 3}}, false, false},
      {&ifs.quad4quad, 4, 9, 4, {{1, 5, 9, 8}, {5, 2, 6, 9}, {8, 9, 7, 4}, {9, 6, 3, 7}},
       {{1, 2}, {2, 3}, {3, 4}, {1, 4}}, true, false},
      {&ifs.quad2quad, 4, 6, 2, {{1, 5, 6, 4}, {5, 2, 3, 6}}, {{1, 2}, {3, 4}}, false, true},
  };
  for (const Conv& cv : convs) {
    const InterfaceTable& t = *cv.t;
    const int n = cv.n, k = cv.k;
    if (t.nodes.size() != t.size() * k || t.slaves.size() != t.size() * cv.ns)
      fail("interface table sizes are inconsistent");
    for (std::size_t i = 0; i < t.size(); ++i) {
      const Index mc = t.master_cell(i);
      const int mf = t.master_face(i);
      const RowId* nd = t.nodes.data() + k * i;
      std::vector<Index> corners;
      face_of(m, mc, mf, &corners);
      if (int(corners.size()) != n) {
        fail("interface master face has the wrong shape");
        continue;
      }
      ++role[{mc, mf}];
      int shift = 0;
      if (cv.rotated && nd[0] == corners[1]) shift = 1;
      for (int j = 0; j < n; ++j)
        if (nd[j] != corners[(j + shift) % n]) fail("interface " + std::to_string(i) + ": n1..n" + std::to_string(n) + " are not the master's face in its order");
      // Hanging nodes at the formulas' positions.
      const double scale = cell_size(m, mc);
      for (std::size_t j = 0; j < cv.mids.size(); ++j)
        for (int d = 0; d < 3; ++d) {
          const double want = 0.5 * (m.point(nd[cv.mids[j][0] - 1])[d] + m.point(nd[cv.mids[j][1] - 1])[d]);
          if (std::fabs(m.point(nd[n + j])[d] - want) > o.tolerance * scale)
            fail("interface " + std::to_string(i) + ": hanging node off its edge midpoint");
        }
      if (cv.centre)
        for (int d = 0; d < 3; ++d) {
          const double want = 0.25 * (m.point(nd[0])[d] + m.point(nd[1])[d] + m.point(nd[2])[d] + m.point(nd[3])[d]);
          if (std::fabs(m.point(nd[8])[d] - want) > o.tolerance * scale)
            fail("interface " + std::to_string(i) + ": face centre n9 misplaced");
        }
      Vec3 sum = face_area_vector(m, corners.data(), n);
      for (int s = 0; s < cv.ns; ++s) {
        const Index sc = t.slave_cell(i, s);
        const int sf = t.slave_face(i, s);
        ++role[{sc, sf}];
        Key want;
        for (int j = 0; j < n; ++j) want.push_back(nd[cv.slaves[s][j] - 1]);
        std::sort(want.begin(), want.end());
        std::vector<Index> ordered;
        if (face_of(m, sc, sf, &ordered) != want)
          fail("interface " + std::to_string(i) + ": slave " + std::to_string(s + 1) + " is not the convention's child face");
        if (m.level[sc] != m.level[mc] + 1 && o.require_balance)
          fail("interface " + std::to_string(i) + ": slave level is not master level + 1");
        const Vec3 a = face_area_vector(m, ordered.data(), n);
        for (int d = 0; d < 3; ++d) sum[d] += a[d];
      }
      if (norm(sum) > o.tolerance * scale * scale * 10)
        fail("interface " + std::to_string(i) + ": master and slave areas do not cancel");
    }
  }

  // Conforming faces: the remaining faces pair up with equal node sets.
  std::map<Key, std::vector<std::pair<Index, int>>> open;
  for (Index c = 0; c < nc; ++c)
    for (int f = 0; f < shape(m.type[c]).faces; ++f) {
      auto it = role.find({c, f});
      const int r = it == role.end() ? 0 : it->second;
      if (r > 1) fail("cell " + std::to_string(c) + " face " + std::to_string(f) + " is accounted for " + std::to_string(r) + " times");
      if (r == 0) open[face_of(m, c, f)].push_back({c, f});
    }
  for (const auto& [key, cf] : open) {
    if (cf.size() != 2) {
      fail("cell " + std::to_string(cf[0].first) + " face " + std::to_string(cf[0].second) + " is open (" + std::to_string(cf.size()) + " cells)");
      continue;
    }
    if (m.level[cf[0].first] != m.level[cf[1].first])
      fail("conforming face between levels " + std::to_string(m.level[cf[0].first]) + " and " + std::to_string(m.level[cf[1].first]));
  }

  // Closed cells: the face-area vectors of each cell sum to zero.
  for (Index c = 0; c < nc; ++c) {
    Vec3 s{0, 0, 0};
    double total = 0;
    for (int f = 0; f < shape(m.type[c]).faces; ++f) {
      std::vector<Index> nodes;
      face_of(m, c, f, &nodes);
      const Vec3 a = face_area_vector(m, nodes.data(), int(nodes.size()));
      for (int d = 0; d < 3; ++d) s[d] += a[d];
      total += norm(a);
    }
    if (norm(s) > o.tolerance * total) fail("cell " + std::to_string(c) + " is not closed");
  }
  return bad;
}

}  // namespace immerse::test
