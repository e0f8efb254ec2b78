#include <tbb/parallel_for.h>

#include <algorithm>

#include "core/error.hpp"
#include "io/mesh_input.hpp"
#include "refine/adjacency.hpp"

namespace immerse {
namespace {

// The box's sides, xmin to zmax, by the hex local face that lies on each in
// make_cartesian's corner order (faces 0 z-, 1 y-, 2 x+, 3 y+, 4 x-, 5 z+):
// the side's axis and direction, the face it meets in the neighbour beyond
// it, and the patch tag where the box ends.
struct Side {
  int face, axis, step, opposite, tag;
};
constexpr Side kSides[6] = {{4, 0, -1, 2, 1}, {2, 0, 1, 4, 2}, {1, 1, -1, 3, 3},
                            {3, 1, 1, 1, 4},  {0, 2, -1, 5, 5}, {5, 2, 1, 0, 6}};

// The cell at grid place `at` one step beyond side sd, and whether that
// is still inside a grid of `cells`.
bool inside_beyond(const Side& sd, const Index at[3], const std::array<Index, 3>& cells) {
  const Index to = at[sd.axis] + sd.step;
  return to >= 0 && to < cells[sd.axis];
}

}  // namespace

Mesh make_cartesian(const CartesianSpec& s) {
  for (int d = 0; d < 3; ++d) {
    if (s.cells[d] < 1) throw InputError("", "cartesian: cell counts must be at least 1");
    if (!(s.hi[d] > s.lo[d])) throw InputError("", "cartesian: max must exceed min on every axis");
  }
  const Index nx = s.cells[0], ny = s.cells[1], nz = s.cells[2];
  if (double(nx + 1) * double(ny + 1) * double(nz + 1) > double(kMaxNodes))
    throw InputError("", "cartesian: more nodes than one partition holds (" + std::to_string(kMaxNodes) + ")");
  // Sized first and filled in parallel: grown by push_back, the arrays were
  // copied as they doubled and first touched by one thread (slow to fault in
  // on a virtual machine).
  const Index nn = (nx + 1) * (ny + 1) * (nz + 1), nc = nx * ny * nz;
  if (8 * double(nc) > double(kMaxConnectivity))
    throw InputError("", "cartesian: more cell corners than one partition holds (" + std::to_string(kMaxConnectivity) + ")");
  Mesh m;
  m.xyz.resize(3 * std::size_t(nn));
  tbb::parallel_for(Index(0), nz + 1, [&](Index k) {
    for (Index j = 0; j <= ny; ++j)
      for (Index i = 0; i <= nx; ++i) {
        double* p = &m.xyz[3 * std::size_t(i + (nx + 1) * (j + (ny + 1) * k))];
        p[0] = s.lo[0] + (s.hi[0] - s.lo[0]) * double(i) / double(nx);
        p[1] = s.lo[1] + (s.hi[1] - s.lo[1]) * double(j) / double(ny);
        p[2] = s.lo[2] + (s.hi[2] - s.lo[2]) * double(k) / double(nz);
      }
  });
  auto node = [&](Index i, Index j, Index k) { return i + (nx + 1) * (j + (ny + 1) * k); };
  m.type.resize(nc);
  m.level.resize(nc);
  m.root.resize(nc);
  m.input_tag.resize(nc);
  m.offsets.resize(nc + 1);
  m.nodes.resize(8 * std::size_t(nc));
  tbb::parallel_for(Index(0), nz, [&](Index k) {
    for (Index j = 0; j < ny; ++j)
      for (Index i = 0; i < nx; ++i) {
        const Index c = i + nx * (j + ny * k);
        const Index v[8] = {node(i, j, k),         node(i + 1, j, k),     node(i + 1, j + 1, k),
                            node(i, j + 1, k),     node(i, j, k + 1),     node(i + 1, j, k + 1),
                            node(i + 1, j + 1, k + 1), node(i, j + 1, k + 1)};
        std::copy(v, v + 8, m.nodes.begin() + 8 * c);
        m.type[c] = CellType::Hex;
        m.level[c] = 0;
        m.root[c] = std::int32_t(c);
        m.input_tag[c] = c;
        m.offsets[c + 1] = Offset(8 * (c + 1));
      }
  });
  m.offsets[0] = 0;
  m.patches = {{1, "xmin"}, {2, "xmax"}, {3, "ymin"}, {4, "ymax"}, {5, "zmin"}, {6, "zmax"}};
  for (Index k = 0; k < nz; ++k)
    for (Index j = 0; j < ny; ++j)
      for (Index i = 0; i < nx; ++i) {
        const Index c = i + nx * (j + ny * k), at[3] = {i, j, k};
        for (const Side& sd : kSides)
          if (!inside_beyond(sd, at, s.cells)) {
            m.boundary.cell.push_back(c);
            m.boundary.face.push_back(std::int8_t(sd.face));
            m.boundary.tag.push_back(sd.tag);
          }
      }
  return m;
}

Adjacency cartesian_adjacency(const CartesianSpec& s) {
  const Index nx = s.cells[0], ny = s.cells[1], nz = s.cells[2], nc = nx * ny * nz;
  IMMERSE_VERIFY(nc <= Adjacency::kMaxCells, "more cells than 32-bit adjacency codes hold");
  Adjacency a;
  a.code.resize(std::size_t(nc) * kMaxFaces);
  const Index stride[3] = {1, nx, nx * ny};  // from a cell to the next along each axis
  tbb::parallel_for(Index(0), nz, [&](Index k) {
    for (Index j = 0; j < ny; ++j)
      for (Index i = 0; i < nx; ++i) {
        const Index c = i + nx * (j + ny * k);
        const Index at[3] = {i, j, k};
        for (const Side& sd : kSides)
          a.code[std::size_t(c) * kMaxFaces + sd.face] =
              inside_beyond(sd, at, s.cells) ? AdjCode(pack_cf(c + sd.step * stride[sd.axis], sd.opposite))
                                             : Adjacency::kBoundary;
      }
  });
  return a;
}

}  // namespace immerse
