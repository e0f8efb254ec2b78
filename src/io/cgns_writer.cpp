// CGNS output through the CGNS mid-level library (libcgns, HDF5 files).
//
// Layout (one base, one zone):
//
//   /Base                          CellDimension 3, PhysicalDimension 3
//     ImmerseVersion, ImmerseConfig    Descriptor_t: tool version, effective TOML
//     DataClass                    NormalizedByUnknownDimensional
//     /Zone                        Unstructured; VertexSize N, CellSize C
//       GridCoordinates            CoordinateX/Y/Z, RealDouble, node i = CGNS node i+1,
//                                  DimensionalExponents of a length
//       Tetra, Pyramids, Prisms, Hexahedra
//                                  Elements_t TETRA_4, PYRA_5, PENTA_6, HEXA_8
//       BoundaryTri, BoundaryQuad  Elements_t TRI_3, QUAD_4 (the boundary faces)
//       ZoneBC/<patch name>        BC_t per patch, PointList of face element
//                                  numbers, GridLocation FaceCenter
//       CellData                   FlowSolution_t at CellCenter: level, root
//                                  (DataClass DimensionlessConstant)
//       ImmerseInterfaces          UserDefinedData_t: hanging-face tables and
//                                  the element -> immerse cell map (kDescription;
//                                  DataClass DimensionlessConstant)
//
// Why it looks like this:
// - Element numbers run on across the sections of a zone, and a cell-centred
//   solution is indexed by volume element number 1..C. So the volume sections
//   come first, then the boundary faces (numbers C+1..C+B), which the BC
//   PointLists refer to. Only non-empty sections are written.
// - The mesh's cells are in no particular type order (children replace their
//   parent in place), while a section holds one type. Cells are therefore
//   renumbered type by type, keeping their relative order; the map back is
//   written as ImmerseCellIndex, and every table below uses the CGNS element
//   numbers, so a reader never needs immerse's own cell order.
// - Gmsh's corner order, which the mesh uses, equals CGNS's for linear cells
//   and our local faces are CGNS's face numbering: connectivity is copied with
//   node ids + 1, and local faces need no conversion.
// - CGNS has no construct for hanging nodes in one zone, hence the
//   UserDefinedData. CGNS rejects zero-length arrays, so an empty table is
//   left out; a reader takes a missing table as empty.
// - DataClass: the input mesh carries no unit, so coordinates are lengths
//   (DimensionalExponents) in an unknown unit (DataClass set once on the base
//   and inherited); levels and index tables are plain numbers. Without these
//   cgnscheck warns on every array.
// - Index data are written as cgsize_t, with the matching DataType
//   (Debian's libcgns is a legacy 32-bit build: Integer), so the library's
//   own element and point types and ours never differ.
#include <algorithm>
#include <array>
#include <cctype>
#include <cstdint>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include <cgnslib.h>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/writers.hpp"

namespace immerse {
namespace {

constexpr CGNS_ENUMT(DataType_t) kSizeType =
    sizeof(cgsize_t) == 8 ? CGNS_ENUMV(LongInteger) : CGNS_ENUMV(Integer);

struct SectionKind {
  const char* name;
  CGNS_ENUMT(ElementType_t) type;
  int corners;
};

// Indexed by CellType: the order of the enum is the order of the sections.
constexpr std::array<SectionKind, kNumCellTypes> kVolumeSections{{
    {"Tetra", CGNS_ENUMV(TETRA_4), 4},
    {"Pyramids", CGNS_ENUMV(PYRA_5), 5},
    {"Prisms", CGNS_ENUMV(PENTA_6), 6},
    {"Hexahedra", CGNS_ENUMV(HEXA_8), 8},
}};
static_assert(int(CellType::Tet) == 0 && int(CellType::Pyramid) == 1 &&
              int(CellType::Prism) == 2 && int(CellType::Hex) == 3);

// Indexed by face node count - 3.
constexpr std::array<SectionKind, 2> kBoundarySections{{
    {"BoundaryTri", CGNS_ENUMV(TRI_3), 3},
    {"BoundaryQuad", CGNS_ENUMV(QUAD_4), 4},
}};

constexpr const char* kInterfacesNode = "ImmerseInterfaces";
constexpr const char* kDescription =
    "Hanging-face interfaces of immerse (docs/format.md, /interfaces), in CGNS numbering.\n"
    "Element numbers are this zone's (1-based, across all sections); local faces are\n"
    "0-based in the CGNS face numbering of the element's type; node ids are 1-based.\n"
    "Dimensions are listed first index fastest (CGNS/Fortran order).\n"
    "  Tri4Tri_Master   (2, T)     per interface: master element, master local face\n"
    "  Tri4Tri_Nodes    (6, T)     n1..n6: master corners n1..n3 in the master's face order,\n"
    "                              n4 = mid(n1,n2), n5 = mid(n2,n3), n6 = mid(n1,n3)\n"
    "  Tri4Tri_Slaves   (2, 4, T)  (element, local face) of the slaves T1..T4:\n"
    "                              {n1,n4,n6}, {n4,n2,n5}, {n6,n5,n3}, {n4,n5,n6}\n"
    "  Quad4Quad_Master (2, Q)     as Tri4Tri_Master\n"
    "  Quad4Quad_Nodes  (9, Q)     n1..n4 master corners, n5 = mid(n1,n2), n6 = mid(n2,n3),\n"
    "                              n7 = mid(n3,n4), n8 = mid(n1,n4), n9 = face centre\n"
    "  Quad4Quad_Slaves (2, 4, Q)  slaves Q1..Q4: {n1,n5,n9,n8}, {n5,n2,n6,n9},\n"
    "                              {n8,n9,n7,n4}, {n9,n6,n3,n7}\n"
    "  ImmerseCellIndex (C)        per volume element 1..C, its 0-based cell index in\n"
    "                              immerse's native file\n"
    "A table with no rows is not written.";

// Element numbers for items sorted into consecutive sections by key: items of
// key 0 first, then key 1, ..., each keeping its relative order.
struct Numbering {
  std::vector<cgsize_t> number;  // per item
  std::vector<cgsize_t> first;   // per key, plus one past the last: first[k+1] - first[k] items
};

Numbering number_by_key(const std::vector<int>& key, int nkeys, cgsize_t start) {
  Numbering n;
  n.first.assign(nkeys + 1, 0);
  for (int k : key) ++n.first[k + 1];
  n.first[0] = start;
  for (int k = 0; k < nkeys; ++k) n.first[k + 1] += n.first[k];
  std::vector<cgsize_t> next(n.first.begin(), n.first.end() - 1);
  n.number.resize(key.size());
  for (std::size_t i = 0; i < key.size(); ++i) n.number[i] = next[key[i]]++;
  return n;
}

bool is_wall(const std::string& name) {
  std::string low(name);
  std::transform(low.begin(), low.end(), low.begin(), [](unsigned char ch) { return std::tolower(ch); });
  return low.find("wall") != std::string::npos;
}

class Writer {
public:
  Writer(const std::string& path, const std::string& file) : path_(path) {
    ok(cg_open(file.c_str(), CG_MODE_WRITE, &fn_));
    open_ = true;
  }
  ~Writer() {
    if (open_) cg_close(fn_);  // after a failure: the error already thrown wins
  }
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  void close() {
    open_ = false;
    ok(cg_close(fn_));
  }

  void write(const Mesh& m, const Interfaces& ifs, const NativeMeta& meta, const Mask* mask) {
    const Index nc = m.num_cells();
    std::vector<int> cell_key(nc), face_key(m.boundary.size());
    for (Index c = 0; c < nc; ++c) cell_key[c] = int(m.type[c]);
    for (std::size_t i = 0; i < m.boundary.size(); ++i)
      face_key[i] = shape(m.type[m.boundary.cell[i]]).face[m.boundary.face[i]].n - 3;
    fits(m.num_nodes(), "nodes");
    fits(nc + Index(m.boundary.size()), "elements");
    const Numbering cells = number_by_key(cell_key, kNumCellTypes, 1);
    const Numbering faces = number_by_key(face_key, 2, cgsize_t(nc) + 1);

    ok(cg_base_write(fn_, "Base", 3, 3, &base_));
    goto_base();
    describe("ImmerseVersion", "written by immerse " + meta.tool_version);
    describe("ImmerseConfig", meta.config_toml);
    ok(cg_dataclass_write(CGNS_ENUMV(NormalizedByUnknownDimensional)));
    const cgsize_t size[3] = {cgsize_t(m.num_nodes()), cgsize_t(nc), 0};
    ok(cg_zone_write(fn_, base_, "Zone", size, CGNS_ENUMV(Unstructured), &zone_));
    write_coordinates(m);
    write_sections(kVolumeSections, cell_key, cells, [&](std::size_t c, Index* out) {
      const auto cn = m.cell_nodes(Index(c));
      std::copy(cn.begin(), cn.end(), out);
    });
    write_sections(kBoundarySections, face_key, faces, [&](std::size_t i, Index* out) {
      face_nodes(m, m.boundary.cell[i], m.boundary.face[i], out);
    });
    write_bcs(m, faces.number);
    write_cell_data(m, cells.number, mask);
    write_user_data(m, ifs, cells.number);
  }

private:
  void ok(int rc) const {
    if (rc != CG_OK) throw OutputError(path_, std::string("CGNS: ") + cg_get_error());
  }
  void fits(Index n, const char* what) const {
    if (n > Index(std::numeric_limits<cgsize_t>::max()))
      throw OutputError(path_, std::string("CGNS: too many ") + what + " for this libcgns (" +
                                   std::to_string(8 * sizeof(cgsize_t)) + "-bit cgsize_t)");
  }
  void goto_base() const { ok(cg_goto(fn_, base_, "end")); }
  void goto_zone(const char* child = nullptr) const {
    ok(child ? cg_goto(fn_, base_, "Zone_t", zone_, child, 0, "end")
             : cg_goto(fn_, base_, "Zone_t", zone_, "end"));
  }
  // A Descriptor_t under the current cg_goto position; empty text is left out.
  void describe(const char* name, const std::string& text) const {
    if (!text.empty()) ok(cg_descriptor_write(name, text.c_str()));
  }

  void write_coordinates(const Mesh& m) {
    static constexpr const char* kNames[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
    static constexpr double kLength[5] = {0, 1, 0, 0, 0};  // mass, length, time, temperature, angle
    std::vector<double> x(m.num_nodes());
    for (int d = 0; d < 3; ++d) {
      for (Index n = 0; n < m.num_nodes(); ++n) x[n] = m.point(n)[d];
      int c;
      ok(cg_coord_write(fn_, base_, zone_, CGNS_ENUMV(RealDouble), kNames[d], x.data(), &c));
      ok(cg_goto(fn_, base_, "Zone_t", zone_, "GridCoordinates_t", 1, "DataArray_t", c, "end"));
      ok(cg_exponents_write(CGNS_ENUMV(RealDouble), kLength));
    }
  }

  // One section per non-empty key; nodes_of(item, out) puts the item's
  // 0-based corners, in CGNS order, into out.
  template <std::size_t K, class NodesOf>
  void write_sections(const std::array<SectionKind, K>& kinds, const std::vector<int>& key,
                      const Numbering& num, NodesOf nodes_of) {
    for (std::size_t k = 0; k < K; ++k) {
      const cgsize_t count = num.first[k + 1] - num.first[k];
      if (count == 0) continue;
      const SectionKind& s = kinds[k];
      fits(Index(count) * s.corners, "connectivity entries in one section");
      std::vector<cgsize_t> conn;
      conn.reserve(std::size_t(count) * s.corners);
      Index corners[kMaxCorners];
      for (std::size_t i = 0; i < key.size(); ++i) {
        if (key[i] != int(k)) continue;
        nodes_of(i, corners);
        for (int j = 0; j < s.corners; ++j) conn.push_back(cgsize_t(corners[j] + 1));
      }
      int sec;
      ok(cg_section_write(fn_, base_, zone_, s.name, s.type, num.first[k], num.first[k + 1] - 1, 0,
                          conn.data(), &sec));
    }
  }

  void write_bcs(const Mesh& m, const std::vector<cgsize_t>& face_number) {
    std::map<std::int32_t, std::vector<cgsize_t>> by_tag;
    for (std::size_t i = 0; i < m.boundary.size(); ++i) by_tag[m.boundary.tag[i]].push_back(face_number[i]);
    for (const Patch& p : m.patches) {
      const auto it = by_tag.find(p.tag);
      if (it == by_tag.end()) continue;  // a patch without faces has no BC
      std::vector<cgsize_t>& pts = it->second;
      std::sort(pts.begin(), pts.end());
      const auto type = is_wall(p.name) ? CGNS_ENUMV(BCWall) : CGNS_ENUMV(BCTypeUserDefined);
      int bc;
      ok(cg_boco_write(fn_, base_, zone_, p.name.c_str(), type, CGNS_ENUMV(PointList),
                       cgsize_t(pts.size()), pts.data(), &bc));
      ok(cg_boco_gridlocation_write(fn_, base_, zone_, bc, CGNS_ENUMV(FaceCenter)));
    }
  }

  // Cell-centred values are indexed by volume element number: reorder.
  template <class Out, class In>
  static std::vector<Out> by_element(std::span<const In> per_cell, const std::vector<cgsize_t>& number) {
    std::vector<Out> v(per_cell.size());
    for (std::size_t c = 0; c < per_cell.size(); ++c) v[number[c] - 1] = Out(per_cell[c]);
    return v;
  }

  // level and root, and the mask's cell fields when there is one.
  void write_cell_data(const Mesh& m, const std::vector<cgsize_t>& cell_number, const Mask* mask) {
    int sol, f;
    ok(cg_sol_write(fn_, base_, zone_, "CellData", CGNS_ENUMV(CellCenter), &sol));
    ok(cg_goto(fn_, base_, "Zone_t", zone_, "FlowSolution_t", sol, "end"));
    ok(cg_dataclass_write(CGNS_ENUMV(DimensionlessConstant)));
    const auto level = by_element<std::int32_t>(std::span(m.level), cell_number);
    std::vector<std::int64_t> root(std::size_t(m.num_cells()));
    for (Index c = 0; c < m.num_cells(); ++c) root[cell_number[c] - 1] = m.root_tag(c);
    ok(cg_field_write(fn_, base_, zone_, sol, CGNS_ENUMV(Integer), "level", level.data(), &f));
    ok(cg_field_write(fn_, base_, zone_, sol, CGNS_ENUMV(LongInteger), "root", root.data(), &f));
    if (!mask) return;
    const auto inside = by_element<std::int32_t>(std::span(mask->cell_inside), cell_number);
    const auto body = by_element<std::int32_t>(std::span(mask->cell_body), cell_number);
    ok(cg_field_write(fn_, base_, zone_, sol, CGNS_ENUMV(Integer), "inside", inside.data(), &f));
    ok(cg_field_write(fn_, base_, zone_, sol, CGNS_ENUMV(Integer), "body", body.data(), &f));
    if (!mask->cell_distance.empty()) {
      const auto d = by_element<double>(std::span(mask->cell_distance), cell_number);
      ok(cg_field_write(fn_, base_, zone_, sol, CGNS_ENUMV(RealDouble), "distance", d.data(), &f));
    }
    if (!mask->solid_fraction.empty()) {
      const auto v = by_element<double>(std::span(mask->solid_fraction), cell_number);
      ok(cg_field_write(fn_, base_, zone_, sol, CGNS_ENUMV(RealDouble), "solid_fraction", v.data(), &f));
    }
  }

  // An index array under the current cg_goto position; dims first index fastest.
  void write_array(const std::string& name, std::vector<cgsize_t> dims, const std::vector<cgsize_t>& v) const {
    if (v.empty()) return;  // CGNS rejects zero-length arrays
    ok(cg_array_write(name.c_str(), kSizeType, int(dims.size()), dims.data(), v.data()));
  }

  // Packed (cell, local face)s -> (element number, local face) pairs.
  static std::vector<cgsize_t> to_elements(std::span<const RowFace> cfs,
                                           const std::vector<cgsize_t>& cell_number) {
    std::vector<cgsize_t> v(2 * cfs.size());
    for (std::size_t i = 0; i < cfs.size(); ++i) {
      v[2 * i] = cell_number[cf_cell(cfs[i])];
      v[2 * i + 1] = cgsize_t(cf_face(cfs[i]));
    }
    return v;
  }

  void write_table(const std::string& prefix, const InterfaceTable& t, int k,
                   const std::vector<cgsize_t>& cell_number) const {
    const cgsize_t n = cgsize_t(t.size());
    std::vector<cgsize_t> nodes(t.nodes.size());
    std::transform(t.nodes.begin(), t.nodes.end(), nodes.begin(), [](Index v) { return cgsize_t(v + 1); });
    write_array(prefix + "_Master", {2, n}, to_elements(t.master, cell_number));
    write_array(prefix + "_Nodes", {k, n}, nodes);
    write_array(prefix + "_Slaves", {2, cgsize_t(t.slaves_per_row), n}, to_elements(t.slaves, cell_number));
  }

  void write_user_data(const Mesh& m, const Interfaces& ifs, const std::vector<cgsize_t>& cell_number) {
    goto_zone();
    ok(cg_user_data_write(kInterfacesNode));
    goto_zone(kInterfacesNode);
    describe("Description", kDescription);
    ok(cg_dataclass_write(CGNS_ENUMV(DimensionlessConstant)));
    write_table("Tri4Tri", ifs.tri4tri, 6, cell_number);
    write_table("Quad4Quad", ifs.quad4quad, 9, cell_number);
    write_table("Quad2Quad", ifs.quad2quad, 6, cell_number);  // in-plane refinement only; empty is skipped
    std::vector<cgsize_t> cell_index(m.num_cells());
    for (Index c = 0; c < m.num_cells(); ++c) cell_index[cell_number[c] - 1] = cgsize_t(c);
    write_array("ImmerseCellIndex", {cgsize_t(cell_index.size())}, cell_index);
  }

  std::string path_;
  int fn_ = 0, base_ = 0, zone_ = 0;
  bool open_ = false;
};

}  // namespace

void write_cgns(const std::string& path, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta,
                const Mask* mask) {
  AtomicFile out(path, "", meta.durable);
  {
    Writer w(path, out.temp_path());  // closed (on failure too) before the temporary goes
    w.write(m, ifs, meta, mask);
    w.close();
  }
  out.commit();
}

}  // namespace immerse
