// The four volume shapes and their conventions, as data.
//
// Corner order is Gmsh's, which for linear cells equals CGNS's:
//
//   TETRA4          PYRA5             PRISM6            HEXA8
//       3               4              3-----5           7-------6
//      /|\            /|\ \            |\   /|          /|      /|
//     / | \          / | \ \           | \ / |         4-------5 |
//    0--|--2        3--|--\-2          |  4  |         | 3-----|-2
//     \ | /          \ |   \/          0--|--2         |/      |/
//       1              0----1           \ | /          0-------1
//                                         1
//
// Local faces follow the CGNS numbering, 0-based, and are oriented outward
// (right-hand rule gives the outward normal). Everything that depends on the
// shape goes through these tables: no per-shape branches in common code.
#pragma once
#include <array>
#include <cstdint>
#include <string_view>

namespace immerse {

enum class CellType : std::uint8_t { Tet = 0, Pyramid = 1, Prism = 2, Hex = 3 };
inline constexpr int kNumCellTypes = 4;
inline constexpr int kMaxCorners = 8;
inline constexpr int kMaxFaces = 6;

struct FaceDef {
  std::int8_t n;                    // 3 (triangle) or 4 (quadrilateral)
  std::array<std::int8_t, 4> v;     // local corners, outward orientation
};

struct ShapeDef {
  std::string_view name;            // as the paper names it
  std::int8_t corners;
  std::int8_t faces;
  std::array<FaceDef, kMaxFaces> face;
  std::uint8_t gmsh_type;           // Gmsh element type code
  std::uint8_t vtk_type;            // VTK cell type code
  std::array<std::int8_t, kMaxCorners> vtk_order;  // vtk corner i = our corner vtk_order[i]
};

inline constexpr std::array<ShapeDef, kNumCellTypes> kShapes{{
    {"TETRA4", 4, 4,
     {{{3, {0, 2, 1, -1}}, {3, {0, 1, 3, -1}}, {3, {1, 2, 3, -1}}, {3, {2, 0, 3, -1}}, {}, {}}},
     4, 10, {0, 1, 2, 3, -1, -1, -1, -1}},
    {"PYRA5", 5, 5,
     {{{4, {0, 3, 2, 1}}, {3, {0, 1, 4, -1}}, {3, {1, 2, 4, -1}}, {3, {2, 3, 4, -1}},
       {3, {3, 0, 4, -1}}, {}}},
     7, 14, {0, 1, 2, 3, 4, -1, -1, -1}},
    // VTK's wedge has its bottom triangle the other way round: [0,2,1,3,5,4].
    {"PRISM6", 6, 5,
     {{{4, {0, 1, 4, 3}}, {4, {1, 2, 5, 4}}, {4, {2, 0, 3, 5}}, {3, {0, 2, 1, -1}},
       {3, {3, 4, 5, -1}}, {}}},
     6, 13, {0, 2, 1, 3, 5, 4, -1, -1}},
    {"HEXA8", 8, 6,
     {{{4, {0, 3, 2, 1}}, {4, {0, 1, 5, 4}}, {4, {1, 2, 6, 5}}, {4, {2, 3, 7, 6}},
       {4, {0, 4, 7, 3}}, {4, {4, 5, 6, 7}}}},
     5, 12, {0, 1, 2, 3, 4, 5, 6, 7}},
}};

constexpr const ShapeDef& shape(CellType t) { return kShapes[static_cast<int>(t)]; }

// Gmsh element type code -> CellType; returns false for anything else.
constexpr bool cell_type_from_gmsh(int gmsh_type, CellType& out) {
  for (int t = 0; t < kNumCellTypes; ++t)
    if (kShapes[t].gmsh_type == gmsh_type) {
      out = static_cast<CellType>(t);
      return true;
    }
  return false;
}

}  // namespace immerse
