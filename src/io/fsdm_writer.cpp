// FSDM HDF5 output (`*.fsdm.h5`): the FlowSimulator data manager layout as
// ONERA's Cassiopee converter reads it (Converter/IO/GenIO_hdffsdm.cpp; the
// only public description, summarised in shared/FORMATS.md), plus immerse's
// hanging-face tables and levels in a group of their own.
//
//   /FS:Mesh                              attribute Version = 2 (int64)
//     UnstructuredCells/
//       Node/                             attribute NumberOfCells = N
//       Datasets/Coordinates/             attributes NumberOfCellTypes = 1,
//                                         NumberOfCells = N, NumberOfVariables = 3,
//                                         SpansAllCells = 1
//         CellType0/                      attribute Name = "Node"
//         Variable0/ Variable1/ Variable2/ attributes Name = "CoordinateX", "CoordinateY",
//                                         "CoordinateZ",
//                                         DataSpecification = "Length"
//         Values                          float64 [N,3]  x y z per node
//       Tetra4/ Pyra5/ Prism6/ Hexa8/     volume cells, one group per type present:
//                                         attribute NumberOfCells = n
//         Cell2Node                       int64 [n,k]  0-based corners, CGNS order
//                                         (= Gmsh = immerse, docs/format.md)
//       Tri3/ Quad4/                      boundary faces, one group per type present:
//                                         attribute NumberOfCells = n
//         Cell2Node                       int64 [n,3|4]  the owner's local face
//                                         order (outward from the domain)
//         CellAttributes/CADGroupID       int32 [n]  patch tag (native /boundary/tag)
//   /Immerse                              attributes Description, format = "immerse",
//                                         version = 1, tool_version
//     Tetra4/CellIndex ... Hexa8/CellIndex      int64 [n]  native cell index of
//                                         each Cell2Node row (rows keep native order)
//     Tri3/BoundaryFaceIndex, Quad4/BoundaryFaceIndex  int64 [n]  native
//                                         boundary face index of each row
//     CellLevel                           int8 [C]   level, native cell order
//     CellRoot                            int64 [C]  root, native cell order
//     CellInside, CellBody, CellDistance, CellSolidFraction, NodeInside,
//     NodeBody, NodeDistance              the mask (when the run has bodies),
//                                         as the native /cells and /nodes sets
//     PatchTag                            int32 [P]  patch tags (CADGroupID values)
//     PatchName                           string [P] their names
//     Tri4Tri/{master [T,2], nodes [T,6], slaves [T,4,2]}     int64, exactly
//     Quad4Quad/{master [Q,2], nodes [Q,9], slaves [Q,4,2]}   the native tables
//
// Cells of one type share a group, so FSDM row order is not native cell
// order: cell indices in the interface tables, CellLevel and CellRoot are
// native indices, and a type's CellIndex maps its rows to them (level of row
// i of Hexa8 = CellLevel[Hexa8/CellIndex[i]]). Node ids are the native ones.
// The immerse extras sit outside /FS:Mesh so that FSDM readers see only the
// layout they know. How FSDM itself stores hanging nodes is not public.
// Integers are written as native int64 (Cassiopee converts on read), strings
// as fixed-length ASCII like the native file.
#include <array>
#include <stdexcept>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/h5_util.hpp"
#include "io/writers.hpp"

namespace immerse {
namespace {

using h5::Handle;

// FSDM group name of each volume type, indexed by CellType.
constexpr std::array<const char*, kNumCellTypes> kVolumeGroup{"Tetra4", "Pyra5", "Prism6", "Hexa8"};
// FSDM group name of a boundary face, indexed by its number of nodes - 3.
constexpr std::array<const char*, 2> kFaceGroup{"Tri3", "Quad4"};

// Rows of one FSDM element group: corners [n,k] and the native index of each.
struct Rows {
  int k = 0;
  std::vector<Index> nodes;
  std::vector<Index> index;
  std::vector<std::int32_t> tag;  // boundary faces only
};

void write_element_group(hid_t uc, hid_t extra, const char* name, const Rows& r,
                         const char* index_name, bool boundary) {
  const hsize_t n = r.index.size();
  Handle g = h5::create_group(uc, name);
  h5::attr_int64(g, "NumberOfCells", {Index(n)});
  h5::write(g, "Cell2Node", r.nodes, {n, hsize_t(r.k)});
  if (boundary) {
    Handle a = h5::create_group(g, "CellAttributes");
    h5::write(a, "CADGroupID", r.tag);
  }
  Handle e = h5::create_group(extra, name);
  h5::write(e, index_name, r.index);
}

void write_coordinates(hid_t uc, const Mesh& m) {
  const Index nn = m.num_nodes();
  {
    Handle node = h5::create_group(uc, "Node");
    h5::attr_int64(node, "NumberOfCells", {nn});
  }
  Handle ds = h5::create_group(uc, "Datasets");
  Handle c = h5::create_group(ds, "Coordinates");
  h5::attr_int64(c, "NumberOfCellTypes", {1});
  h5::attr_int64(c, "NumberOfCells", {nn});
  h5::attr_int64(c, "NumberOfVariables", {3});
  h5::attr_int64(c, "SpansAllCells", {1});
  {
    Handle t = h5::create_group(c, "CellType0");
    h5::attr_string(t, "Name", "Node");
  }
  constexpr std::array<const char*, 3> kAxis{"CoordinateX", "CoordinateY", "CoordinateZ"};
  for (int d = 0; d < 3; ++d) {
    Handle v = h5::create_group(c, "Variable" + std::to_string(d));
    h5::attr_string(v, "Name", kAxis[d]);
    h5::attr_string(v, "DataSpecification", "Length");
  }
  h5::write(c, "Values", m.xyz, {hsize_t(nn), 3});
}

void write_file(hid_t file, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta, const Mask* mask) {
  Handle fs = h5::create_group(file, "FS:Mesh");
  h5::attr_int64(fs, "Version", {2});
  Handle uc = h5::create_group(fs, "UnstructuredCells");
  Handle extra = h5::create_group(file, "Immerse");
  h5::attr_string(extra, "Description",
                  "immerse extras for the FSDM mesh in /FS:Mesh: native cell and boundary face "
                  "index of each element row, level and root per native cell, patch names, "
                  "and the Tri4Tri/Quad4Quad hanging-face tables in native cell numbering "
                  "(see immerse docs/format.md)");
  h5::attr_string(extra, "format", "immerse");
  h5::attr_int64(extra, "version", {1});
  h5::attr_string(extra, "tool_version", meta.tool_version);

  write_coordinates(uc, m);

  std::array<Rows, kNumCellTypes> cells;
  for (int t = 0; t < kNumCellTypes; ++t) cells[t].k = kShapes[t].corners;
  for (Index c = 0; c < m.num_cells(); ++c) {
    Rows& r = cells[int(m.type[c])];
    const auto cn = m.cell_nodes(c);
    r.nodes.insert(r.nodes.end(), cn.begin(), cn.end());
    r.index.push_back(c);
  }
  for (int t = 0; t < kNumCellTypes; ++t)
    if (!cells[t].index.empty()) write_element_group(uc, extra, kVolumeGroup[t], cells[t], "CellIndex", false);

  std::array<Rows, 2> faces;
  for (int f = 0; f < 2; ++f) faces[f].k = 3 + f;
  const Boundary& b = m.boundary;
  Index fn[4];
  for (std::size_t i = 0; i < b.size(); ++i) {
    const int n = face_nodes(m, b.cell[i], b.face[i], fn);
    Rows& r = faces[n - 3];
    r.nodes.insert(r.nodes.end(), fn, fn + n);
    r.index.push_back(Index(i));
    r.tag.push_back(b.tag[i]);
  }
  for (int f = 0; f < 2; ++f)
    if (!faces[f].index.empty()) write_element_group(uc, extra, kFaceGroup[f], faces[f], "BoundaryFaceIndex", true);

  h5::write(extra, "CellLevel", m.level);
  h5::write_root_tags(extra, "CellRoot", m);
  if (mask) {  // as the native /cells and /nodes datasets, native order
    h5::write(extra, "CellInside", mask->cell_inside);
    h5::write(extra, "CellBody", mask->cell_body);
    h5::write(extra, "NodeInside", mask->node_inside);
    h5::write(extra, "NodeBody", mask->node_body);
    if (!mask->cell_distance.empty()) h5::write(extra, "CellDistance", mask->cell_distance);
    if (!mask->node_distance.empty()) h5::write(extra, "NodeDistance", mask->node_distance);
    if (!mask->solid_fraction.empty()) h5::write(extra, "CellSolidFraction", mask->solid_fraction);
  }
  h5::write_patches(extra, "PatchTag", "PatchName", m.patches);
  h5::write_interface_table(extra, "Tri4Tri", ifs.tri4tri);
  h5::write_interface_table(extra, "Quad4Quad", ifs.quad4quad);
  if (ifs.quad2quad.size()) h5::write_interface_table(extra, "Quad2Quad", ifs.quad2quad);
}

}  // namespace

void write_fsdm(const std::string& path, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta,
                const Mask* mask) {
  AtomicFile out(path, "", meta.durable);
  try {
    h5::write_file(out.temp_path(), [&](hid_t file) { write_file(file, m, ifs, meta, mask); });
  } catch (const std::runtime_error& e) {
    throw OutputError(path, e.what());
  }
  out.commit();
}

}  // namespace immerse
