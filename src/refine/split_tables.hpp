// The paper's isotropic splits ("Mesh refinement", "Elements splitting
// convention"), held as data.
//
// Each parent numbers its nodes in one local list, 1-based as in the paper and
// in the CGNS higher-order elements (see shared/paper/NOTES.md):
// corners first, then edge midpoints, then quadrilateral-face centres, then
// (hexahedron only) the cell centre. Every child is a row of indices into that
// list, copied from the paper exactly. Nothing here is computed; the derived
// child-face tables live in split_faces.hpp.
#pragma once
#include <array>
#include <cstdint>

#include "mesh/cell_shapes.hpp"

namespace immerse {

// How a parent's new node is placed (the paper's midpoint formulas):
// Edge = mean of 2 corners, Face = mean of 4 corners, Centre = mean of 8.
enum class NewNodeKind : std::uint8_t { Edge, Face, Centre };

struct NewNodeDef {
  NewNodeKind kind;
  std::array<std::int8_t, 8> from;  // 1-based corners; unused entries 0
};

struct ChildDef {
  CellType type;
  std::array<std::int8_t, 8> n;     // 1-based local nodes (paper's n_i)
};

struct SplitDef {
  std::int8_t local_nodes;          // corners + new nodes
  std::int8_t new_nodes;
  std::array<NewNodeDef, 19> made;  // made[k] defines local node corners+k+1
  std::int8_t children;
  std::array<ChildDef, 10> child;
};

namespace detail {
using K = NewNodeKind;
using T = CellType;
constexpr NewNodeDef E(int a, int b) { return {K::Edge, {std::int8_t(a), std::int8_t(b)}}; }
constexpr NewNodeDef F(int a, int b, int c, int d) {
  return {K::Face, {std::int8_t(a), std::int8_t(b), std::int8_t(c), std::int8_t(d)}};
}
constexpr NewNodeDef C8() { return {K::Centre, {1, 2, 3, 4, 5, 6, 7, 8}}; }
}  // namespace detail

inline constexpr std::array<SplitDef, kNumCellTypes> kSplits = [] {
  using namespace detail;
  std::array<SplitDef, kNumCellTypes> s{};
  // TETRA4 -> 8 TETRA4. n5..n10 = (1,2) (2,3) (3,1) (1,4) (2,4) (3,4).
  // The inner octahedron is cut along n7-n9, i.e. (3,1)-(2,4).
  s[0] = {10, 6, {E(1, 2), E(2, 3), E(3, 1), E(1, 4), E(2, 4), E(3, 4)}, 8,
          {{{T::Tet, {1, 5, 7, 8}},
            {T::Tet, {5, 2, 6, 9}},
            {T::Tet, {6, 3, 7, 10}},
            {T::Tet, {8, 9, 10, 4}},
            {T::Tet, {5, 7, 8, 9}},
            {T::Tet, {5, 6, 7, 9}},
            {T::Tet, {7, 8, 9, 10}},
            {T::Tet, {7, 9, 6, 10}}}}};
  // PYRA5 -> 6 PYRA5 + 4 TETRA4. n6..n13 edges, n14 = centre of the base.
  s[1] = {14, 9,
          {E(1, 2), E(2, 3), E(3, 4), E(4, 1), E(1, 5), E(2, 5), E(3, 5), E(4, 5), F(1, 2, 3, 4)},
          10,
          {{{T::Pyramid, {1, 6, 14, 9, 10}},
            {T::Pyramid, {6, 2, 7, 14, 11}},
            {T::Pyramid, {9, 14, 8, 4, 13}},
            {T::Pyramid, {14, 7, 3, 8, 12}},
            {T::Pyramid, {10, 11, 12, 13, 5}},
            {T::Pyramid, {10, 13, 12, 11, 14}},
            {T::Tet, {6, 10, 11, 14}},
            {T::Tet, {7, 11, 12, 14}},
            {T::Tet, {8, 12, 13, 14}},
            {T::Tet, {9, 13, 10, 14}}}}};
  // PRISM6 -> 8 PRISM6. n7..n15 edges, n16..n18 centres of the quad faces.
  s[2] = {18, 12,
          {E(1, 2), E(2, 3), E(3, 1), E(1, 4), E(2, 5), E(3, 6), E(4, 5), E(5, 6), E(6, 4),
           F(1, 2, 5, 4), F(2, 3, 6, 5), F(3, 1, 4, 6)},
          8,
          {{{T::Prism, {1, 7, 9, 10, 16, 18}},
            {T::Prism, {7, 2, 8, 16, 11, 17}},
            {T::Prism, {9, 8, 3, 18, 17, 12}},
            {T::Prism, {7, 8, 9, 16, 17, 18}},
            {T::Prism, {10, 16, 18, 4, 13, 15}},
            {T::Prism, {16, 11, 17, 13, 5, 14}},
            {T::Prism, {18, 17, 12, 15, 14, 6}},
            {T::Prism, {16, 17, 18, 13, 14, 15}}}}};
  // HEXA8 -> 8 HEXA8. n9..n20 edges, n21..n26 face centres, n27 cell centre.
  s[3] = {27, 19,
          {E(1, 2), E(2, 3), E(3, 4), E(4, 1), E(1, 5), E(2, 6), E(3, 7), E(4, 8), E(5, 6),
           E(6, 7), E(7, 8), E(8, 5), F(1, 2, 3, 4), F(1, 2, 6, 5), F(2, 3, 7, 6), F(3, 4, 8, 7),
           F(1, 5, 8, 4), F(5, 6, 7, 8), C8()},
          8,
          {{{T::Hex, {1, 9, 21, 12, 13, 22, 27, 25}},
            {T::Hex, {9, 2, 10, 21, 22, 14, 23, 27}},
            {T::Hex, {12, 21, 11, 4, 25, 27, 24, 16}},
            {T::Hex, {21, 10, 3, 11, 27, 23, 15, 24}},
            {T::Hex, {13, 22, 27, 25, 5, 17, 26, 20}},
            {T::Hex, {22, 14, 23, 27, 17, 6, 18, 26}},
            {T::Hex, {25, 27, 24, 16, 20, 26, 19, 8}},
            {T::Hex, {27, 23, 15, 24, 26, 18, 7, 19}}}}};
  return s;
}();

// In-plane splits, for meshes that are one layer of prisms and hexahedra
// extruded along an axis (the paper's two-dimensional cases): the span is not
// split. Not from the paper; same conventions and midpoint formulas. The
// parent must be oriented with its span faces as faces 0 and 5 (hexahedron:
// corners 1..4 on one span boundary, 5..8 on the other) or 3 and 4 (prism:
// the triangles); refine/extruded.cpp reorients cells so. Tetrahedra and
// pyramids have no in-plane split (children 0).
inline constexpr std::array<SplitDef, kNumCellTypes> kInPlaneSplits = [] {
  using namespace detail;
  std::array<SplitDef, kNumCellTypes> s{};
  s[0] = {4, 0, {}, 0, {}};
  s[1] = {5, 0, {}, 0, {}};
  // PRISM6 -> 4 PRISM6. n7..n9 = (1,2) (2,3) (3,1) on the first triangle,
  // n10..n12 = (4,5) (5,6) (6,4) on the second; the inner child is the
  // triangle of midpoints, as in the paper's prism split.
  s[2] = {12, 6, {E(1, 2), E(2, 3), E(3, 1), E(4, 5), E(5, 6), E(6, 4)}, 4,
          {{{T::Prism, {1, 7, 9, 4, 10, 12}},
            {T::Prism, {7, 2, 8, 10, 5, 11}},
            {T::Prism, {9, 8, 3, 12, 11, 6}},
            {T::Prism, {7, 8, 9, 10, 11, 12}}}}};
  // HEXA8 -> 4 HEXA8. n9..n12 = (1,2) (2,3) (3,4) (4,1), n13..n16 =
  // (5,6) (6,7) (7,8) (8,5), n17 = centre(1,2,3,4), n18 = centre(5,6,7,8).
  s[3] = {18, 10,
          {E(1, 2), E(2, 3), E(3, 4), E(4, 1), E(5, 6), E(6, 7), E(7, 8), E(8, 5), F(1, 2, 3, 4),
           F(5, 6, 7, 8)},
          4,
          {{{T::Hex, {1, 9, 17, 12, 5, 13, 18, 16}},
            {T::Hex, {9, 2, 10, 17, 13, 6, 14, 18}},
            {T::Hex, {17, 10, 3, 11, 18, 14, 7, 15}},
            {T::Hex, {12, 17, 11, 4, 16, 18, 15, 8}}}}};
  return s;
}();

enum class SplitKind : std::uint8_t { Isotropic = 0, InPlane = 1 };

constexpr const std::array<SplitDef, kNumCellTypes>& split_tables(SplitKind k) {
  return k == SplitKind::Isotropic ? kSplits : kInPlaneSplits;
}
constexpr const SplitDef& split_def(CellType t, SplitKind k = SplitKind::Isotropic) {
  return split_tables(k)[static_cast<int>(t)];
}

// The paper's Tri4Tri and Quad4Quad conventions: positions in the interface
// node list (1-based n_i) of the hanging nodes and of the four child faces.
//   Tri4Tri:  n4=(1,2) n5=(2,3) n6=(1,3);  T1..T4 = {1,4,6} {4,2,5} {6,5,3} {4,5,6}
//   Quad4Quad: n5=(1,2) n6=(2,3) n7=(3,4) n8=(1,4) n9=centre;
//              Q1..Q4 = {1,5,9,8} {5,2,6,9} {8,9,7,4} {9,6,3,7}
//   Quad2Quad (in-plane mode, not in the paper): n1..n4 the master face's
//              corners in its local order, rotated so that (1,2) and (3,4)
//              are the split edges; n5=(1,2) n6=(3,4); S1, S2 = {1,5,6,4} {5,2,3,6}
inline constexpr std::array<std::array<std::int8_t, 2>, 3> kTriHanging{{{1, 2}, {2, 3}, {1, 3}}};
inline constexpr std::array<std::array<std::int8_t, 3>, 4> kTriSlaves{
    {{1, 4, 6}, {4, 2, 5}, {6, 5, 3}, {4, 5, 6}}};
inline constexpr std::array<std::array<std::int8_t, 2>, 4> kQuadHanging{
    {{1, 2}, {2, 3}, {3, 4}, {1, 4}}};
inline constexpr std::array<std::array<std::int8_t, 4>, 4> kQuadSlaves{
    {{1, 5, 9, 8}, {5, 2, 6, 9}, {8, 9, 7, 4}, {9, 6, 3, 7}}};
inline constexpr std::array<std::array<std::int8_t, 2>, 2> kQuad2Hanging{{{1, 2}, {3, 4}}};
inline constexpr std::array<std::array<std::int8_t, 4>, 2> kQuad2Slaves{{{1, 5, 6, 4}, {5, 2, 3, 6}}};

}  // namespace immerse
