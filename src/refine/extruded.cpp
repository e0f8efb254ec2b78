#include "refine/extruded.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.hpp"
#include "mesh/measures.hpp"
#include "refine/interfaces.hpp"

namespace immerse {
namespace {

// Hexahedron corner orders that put each pair of opposite faces at 0 and 5,
// keeping the orientation: by the pair (0,5), (1,3), (2,4).
constexpr std::array<std::array<int, 8>, 3> kHexReorient{{{0, 1, 2, 3, 4, 5, 6, 7},
                                                         {0, 4, 5, 1, 3, 7, 6, 2},
                                                         {0, 3, 7, 4, 1, 2, 6, 5}}};
constexpr std::array<std::array<int, 2>, 3> kHexOpposite{{{0, 5}, {1, 3}, {2, 4}}};

// Bit f set when face f of cell c is normal to the axis.
unsigned normal_faces(const Mesh& m, Index c, int axis) {
  unsigned bits = 0;
  Index fn[4];
  for (int f = 0; f < shape(m.type[c]).faces; ++f) {
    const int n = face_nodes(m, c, f, fn);
    const Vec3 a = face_area_vector(m, fn, n);
    const double len = std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]);
    if (std::fabs(a[axis]) >= (1 - 1e-9) * len) bits |= 1u << f;
  }
  return bits;
}

std::string describe(const Mesh& m, Index c) {
  return "element " + std::to_string(m.root_tag(c)) + " (" + std::string(shape(m.type[c]).name) + ")";
}

// Why cell c breaks a one-layer extrusion along axis, or "" when it does not.
std::string why_not(const Mesh& m, Index c, int axis, const std::vector<std::uint8_t>& bbits) {
  if (m.type[c] != CellType::Hex && m.type[c] != CellType::Prism)
    return describe(m, c) + ": in-plane refinement takes prisms and hexahedra only";
  const unsigned bits = normal_faces(m, c, axis);
  if (__builtin_popcount(bits) != 2)
    return describe(m, c) + " does not have exactly two faces normal to the span axis";
  if ((bits & bbits[c]) != bits) return describe(m, c) + " has a face normal to the span inside the mesh (more than one layer)";
  if (m.type[c] == CellType::Prism && bits != ((1u << 3) | (1u << 4)))
    return describe(m, c) + ": a prism's triangles must be its span faces";
  if (m.type[c] == CellType::Hex) {
    bool pair = false;
    for (const auto& p : kHexOpposite) pair |= bits == ((1u << p[0]) | (1u << p[1]));
    if (!pair) return describe(m, c) + ": its span faces are not opposite";
  }
  return "";
}

}  // namespace

int detect_extruded_axis(const Mesh& m) {
  const std::vector<std::uint8_t> bbits = boundary_face_bits(m);
  int found = -1;
  for (int axis = 0; axis < 3; ++axis) {
    bool ok = m.num_cells() > 0;
    for (Index c = 0; c < m.num_cells() && ok; ++c) ok = why_not(m, c, axis, bbits).empty();
    if (ok) {
      if (found >= 0) return -1;  // ambiguous (a single cell, say)
      found = axis;
    }
  }
  return found;
}

void prepare_extruded(Mesh& m, int axis, const std::string& file) {
  const std::vector<std::uint8_t> bbits = boundary_face_bits(m);
  for (Index c = 0; c < m.num_cells(); ++c)
    if (std::string why = why_not(m, c, axis, bbits); !why.empty())
      throw InputError(file, "not a one-layer extrusion along " + std::string(1, char('x' + axis)) + ": " + why);
  // Reorient hexahedra; remember the old local face of every boundary face.
  std::vector<int> perm_of(m.num_cells(), 0);
  for (Index c = 0; c < m.num_cells(); ++c) {
    if (m.type[c] != CellType::Hex) continue;
    const unsigned bits = normal_faces(m, c, axis);
    for (int p = 0; p < 3; ++p)
      if (bits == ((1u << kHexOpposite[p][0]) | (1u << kHexOpposite[p][1]))) perm_of[c] = p;
  }
  // New local face of each boundary face: the face with the same corners.
  for (std::size_t i = 0; i < m.boundary.size(); ++i) {
    const Index c = m.boundary.cell[i];
    if (!perm_of[c]) continue;
    Index old[4];
    face_nodes(m, c, m.boundary.face[i], old);
    std::sort(old, old + 4);
    const auto& perm = kHexReorient[perm_of[c]];
    const NodeId* cn = m.nodes.data() + m.offsets[c];
    for (int f = 0; f < 6; ++f) {
      Index now[4];
      for (int k = 0; k < 4; ++k) now[k] = cn[perm[shape(CellType::Hex).face[f].v[k]]];
      std::sort(now, now + 4);
      if (std::equal(now, now + 4, old)) {
        m.boundary.face[i] = std::int8_t(f);
        break;
      }
    }
  }
  for (Index c = 0; c < m.num_cells(); ++c) {
    if (!perm_of[c]) continue;
    NodeId* cn = m.nodes.data() + m.offsets[c];
    NodeId old[8];
    std::copy(cn, cn + 8, old);
    for (int k = 0; k < 8; ++k) cn[k] = old[kHexReorient[perm_of[c]][k]];
  }
  for (Index c = 0; c < m.num_cells(); ++c) {
    const unsigned want = m.type[c] == CellType::Hex ? (1u | (1u << 5)) : ((1u << 3) | (1u << 4));
    IMMERSE_VERIFY(normal_faces(m, c, axis) == want && cell_volume(m, c) > 0, "extruded reorientation");
  }
}

}  // namespace immerse
