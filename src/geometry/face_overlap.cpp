#include "geometry/face_overlap.hpp"

#include <CGAL/AABB_traits.h>
#include <CGAL/AABB_tree.h>
#include <CGAL/AABB_triangle_primitive.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <cmath>

namespace immerse {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
using Point = K::Point_3;
using Triangle = K::Triangle_3;
using Primitive = CGAL::AABB_triangle_primitive<K, std::vector<Triangle>::const_iterator>;
using Tree = CGAL::AABB_tree<CGAL::AABB_traits<K, Primitive>>;

std::optional<std::pair<std::size_t, std::size_t>> find_overlapping_faces(
    const std::vector<double>& f) {
  const std::size_t n = f.size() / 12;
  std::vector<Triangle> tris;
  std::vector<std::size_t> owner;
  auto P = [&](std::size_t i, int k) { const double* p = &f[12 * i + 3 * k]; return Point(p[0], p[1], p[2]); };
  for (std::size_t i = 0; i < n; ++i) {
    tris.emplace_back(P(i, 0), P(i, 1), P(i, 2));
    owner.push_back(i);
    if (P(i, 2) != P(i, 3)) {
      tris.emplace_back(P(i, 0), P(i, 2), P(i, 3));
      owner.push_back(i);
    }
  }
  if (tris.empty()) return std::nullopt;
  Tree tree(tris.cbegin(), tris.cend());
  std::vector<Tree::Primitive_id> hits;
  for (std::size_t i = 0; i < n; ++i) {
    // A short segment through the face's centre along its normal: it meets
    // another face only if that face passes within a millionth of the
    // face's size, i.e. lies on it.
    const int k = P(i, 2) != P(i, 3) ? 4 : 3;
    double c[3] = {0, 0, 0};
    for (int j = 0; j < k; ++j)
      for (int d = 0; d < 3; ++d) c[d] += f[12 * i + 3 * j + d] / k;
    const K::Vector_3 nrm = CGAL::cross_product(P(i, 1) - P(i, 0), P(i, k - 1) - P(i, 0)) +
                            CGAL::cross_product(P(i, 2) - P(i, 1), P(i, 0) - P(i, 1));
    const double len = std::sqrt(nrm.squared_length());
    if (!(len > 0)) continue;
    const double eps = 1e-6 * std::sqrt(len);
    const K::Vector_3 e = nrm * (eps / len);
    const Point pc(c[0], c[1], c[2]);
    hits.clear();
    tree.all_intersected_primitives(K::Segment_3(pc - e, pc + e), std::back_inserter(hits));
    for (const auto& h : hits) {
      const std::size_t j = owner[std::size_t(h - tris.cbegin())];
      if (j != i) return std::make_pair(i, j);
    }
  }
  return std::nullopt;
}

}  // namespace immerse
