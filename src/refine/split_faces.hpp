// Tables derived from split_tables.hpp and cell_shapes.hpp at compile time:
// for every child face, the parent face it lies on (-1 for a face inside the
// parent). Derived rather than typed so that they cannot drift from the
// paper's child lists; tests/test_split_tables.cpp checks them geometrically.
//
// A child face lies on parent face f exactly when all its nodes do. A corner
// lies on the faces that contain it, an edge midpoint on the faces containing
// both ends, a face centre on its own face, the cell centre on none.
#pragma once
#include <array>
#include <cstdint>

#include "refine/split_tables.hpp"

namespace immerse {

using ChildFaceTable = std::array<std::array<std::array<std::int8_t, kMaxFaces>, 10>, kNumCellTypes>;

namespace detail {
constexpr std::uint8_t faces_with_corner(const ShapeDef& s, int c) {
  std::uint8_t m = 0;
  for (int f = 0; f < s.faces; ++f)
    for (int k = 0; k < s.face[f].n; ++k)
      if (s.face[f].v[k] == c) m |= std::uint8_t(1u << f);
  return m;
}
// Bitmask of parent faces containing local node `ln` (0-based local index).
constexpr std::uint8_t faces_with_node(const SplitDef& d, CellType t, int ln) {
  const ShapeDef& s = shape(t);
  if (ln < s.corners) return faces_with_corner(s, ln);
  const NewNodeDef& nd = d.made[ln - s.corners];
  if (nd.kind == NewNodeKind::Centre) return 0;
  std::uint8_t m = 0xff;
  const int k = nd.kind == NewNodeKind::Edge ? 2 : 4;
  for (int i = 0; i < k; ++i) m &= faces_with_corner(s, nd.from[i] - 1);
  return m;
}
}  // namespace detail

constexpr ChildFaceTable child_face_table(const std::array<SplitDef, kNumCellTypes>& splits) {
  ChildFaceTable tab{};
  for (int t = 0; t < kNumCellTypes; ++t) {
    const SplitDef& d = splits[t];
    for (int c = 0; c < 10; ++c)
      for (int f = 0; f < kMaxFaces; ++f) tab[t][c][f] = -1;
    for (int c = 0; c < d.children; ++c) {
      const ChildDef& ch = d.child[c];
      const ShapeDef& cs = shape(ch.type);
      for (int f = 0; f < cs.faces; ++f) {
        std::uint8_t m = 0xff;
        for (int k = 0; k < cs.face[f].n; ++k)
          m &= detail::faces_with_node(d, static_cast<CellType>(t), ch.n[cs.face[f].v[k]] - 1);
        for (int pf = 0; pf < kMaxFaces; ++pf)
          if (m == (1u << pf)) tab[t][c][f] = std::int8_t(pf);
      }
    }
  }
  return tab;
}

inline constexpr ChildFaceTable kChildFaceParent = child_face_table(kSplits);
inline constexpr ChildFaceTable kChildFaceParentInPlane = child_face_table(kInPlaneSplits);

constexpr const ChildFaceTable& child_face_parent(SplitKind k) {
  return k == SplitKind::Isotropic ? kChildFaceParent : kChildFaceParentInPlane;
}

}  // namespace immerse
