#include <tbb/parallel_for.h>

#include <algorithm>

#include "core/error.hpp"
#include "geometry/face_overlap.hpp"
#include "mesh/face_key.hpp"
#include "mesh/face_match.hpp"
#include "mesh/key_map.hpp"
#include "mesh/measures.hpp"
#include "io/mesh_input.hpp"

namespace immerse {
namespace {

std::string describe(const Mesh& m, Index c) {
  return "element " + std::to_string(m.root_tag(c)) + " (" + std::string(shape(m.type[c]).name) + ")";
}

}  // namespace

void check_input_mesh(Mesh& m, const RawBoundary& raw, const std::string& file) {
  const Index nc = m.num_cells();
  if (nc == 0) throw InputError(file, "no volume elements (TETRA4, HEXA8, PRISM6 or PYRA5)");
  if (m.num_nodes() > kMaxNodes) throw InputError(file, "too many nodes for one partition");

  // Inverted or flat cells. Flat is a volume at round-off of the cell's
  // extent cubed: such a cell (Gmsh writes flat pyramids now and then) can
  // come out slightly positive, and its children inverted.
  std::vector<double> vol(nc);
  std::vector<std::uint8_t> flat(nc);
  tbb::parallel_for(Index(0), nc, [&](Index c) {
    double lo[3], hi[3];
    cell_bbox(m, c, lo, hi);
    const double ext = std::max({hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]});
    vol[c] = cell_volume(m, c);
    flat[c] = !(vol[c] > 1e-12 * ext * ext * ext);
  });
  for (Index c = 0; c < nc; ++c)
    if (flat[c])
      throw InputError(file, describe(m, c) + " is inverted or flat (volume " +
                                 std::to_string(vol[c]) + ")");

  const FaceMatch fm = match_faces(m, true);
  if (!fm.overused.empty()) {
    std::string who;
    for (std::size_t i = 0; i < fm.overused.size() && i < 3; ++i)
      who += (i ? ", " : "") + describe(m, cf_cell(fm.overused[i]));
    throw InputError(file, "one face is shared by more than two elements: " + who);
  }

  // Tangled cells: two cells on the same side of the face they share list
  // its corners in the same cyclic order, where neighbours list them in
  // opposite orders. Each volume is positive; Gmsh 4.8 writes such meshes.
  for (const auto& [a, b] : fm.pairs) {
    Index fa[4], fb[4];
    const int n = face_nodes(m, cf_cell(a), cf_face(a), fa);
    face_nodes(m, cf_cell(b), cf_face(b), fb);
    int p = 0;
    while (p < n && fb[p] != fa[0]) ++p;
    if (p < n && fb[(p + 1) % n] == fa[1])
      throw InputError(file, describe(m, cf_cell(a)) + " and " + describe(m, cf_cell(b)) +
                                 " overlap: they lie on the same side of the face they share");
  }

  // Attach boundary elements to the unmatched (boundary) faces.
  std::vector<std::uint8_t> attached(fm.unmatched.size(), 0);
  Index fn[4];
  for (std::size_t i = 0; i < raw.tag.size(); ++i) {
    const Index* bn = raw.nodes.data() + 4 * i;
    const int k = bn[3] == -1 ? 3 : 4;  // -1 pads triangles; <= -2 marks unused nodes
    const Index u = fm.find_unmatched(bn, k);
    if (u < 0)
      throw InputError(file, "boundary element " + std::to_string(raw.id[i]) + " (" +
                                 (k == 3 ? "TRI3" : "QUAD4") +
                                 ") is not a boundary face of any volume element");
    if (attached[u]++) continue;  // in two groups: the first wins
    m.boundary.cell.push_back(cf_cell(fm.unmatched[u]));
    m.boundary.face.push_back(std::int8_t(cf_face(fm.unmatched[u])));
    m.boundary.tag.push_back(raw.tag[i]);
  }

  // Conformity: the faces seen once must form a closed surface, each edge
  // used by an even number of them. A hanging node leaves an edge used once.
  std::vector<std::pair<std::uint64_t, CellFace>> edges;
  edges.reserve(fm.unmatched.size() * 4);
  for (CellFace cf : fm.unmatched) {
    const int n = face_nodes(m, cf_cell(cf), cf_face(cf), fn);
    for (int e = 0; e < n; ++e) edges.push_back({edge_key(fn[e], fn[(e + 1) % n]), cf});
  }
  std::sort(edges.begin(), edges.end());
  for (std::size_t i = 0; i < edges.size();) {
    std::size_t j = i + 1;
    while (j < edges.size() && edges[j].first == edges[i].first) ++j;
    if ((j - i) % 2 == 1)
      throw InputError(file, "mesh is not conforming: " + describe(m, cf_cell(edges[i].second)) +
                                 " has a face edge that no neighbouring face shares");
    i = j;
  }

  // Separately meshed blocks on a shared surface: faces on top of each other.
  {
    std::vector<double> pts;
    pts.reserve(fm.unmatched.size() * 12);
    for (CellFace cf : fm.unmatched) {
      const int n = face_nodes(m, cf_cell(cf), cf_face(cf), fn);
      for (int k = 0; k < 4; ++k) {
        const double* p = m.point(fn[k < n ? k : n - 1]);
        pts.insert(pts.end(), p, p + 3);
      }
    }
    if (auto hit = find_overlapping_faces(pts))
      throw InputError(file, "mesh is not conforming: a face of " +
                                 describe(m, cf_cell(fm.unmatched[hit->first])) +
                                 " lies on a face of " +
                                 describe(m, cf_cell(fm.unmatched[hit->second])) +
                                 " without sharing its nodes (blocks meshed separately?)");
  }

  // Boundary faces without a physical group.
  bool unassigned = false;
  for (std::size_t u = 0; u < fm.unmatched.size(); ++u)
    if (!attached[u]) {
      m.boundary.cell.push_back(cf_cell(fm.unmatched[u]));
      m.boundary.face.push_back(std::int8_t(cf_face(fm.unmatched[u])));
      m.boundary.tag.push_back(0);
      unassigned = true;
    }
  if (unassigned) m.patches.push_back({0, "unassigned"});
}

}  // namespace immerse
