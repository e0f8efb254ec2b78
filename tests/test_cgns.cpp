// The CGNS writer, read back through the CGNS library: the refined hybrid
// mesh (all four cell types, both interface kinds) must come back as the
// native mesh, through the file's own element -> cell map; failed writes
// leave nothing at the target.
//
// The CGNS conventions the checks use (element type codes, face numbering,
// 1-based indices) are written out here from the CGNS SIDS, not taken from
// the writer or from src/mesh/cell_shapes.hpp.
#include <gtest/gtest.h>

#include <cgnslib.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "geometry/body_index.hpp"
#include "io/mesh_input.hpp"
#include "io/writers.hpp"
#include "refine/pipeline.hpp"
#include "support/fixtures.hpp"

using namespace immerse;
namespace fs = std::filesystem;

namespace {

#define CG_ASSERT(call) ASSERT_EQ((call), CG_OK) << #call << ": " << cg_get_error()

// CGNS element type of a cell, by its Gmsh code (docs/format.md).
CGNS_ENUMT(ElementType_t) cgns_type_of_gmsh(int gmsh) {
  switch (gmsh) {
    case 4: return CGNS_ENUMV(TETRA_4);
    case 7: return CGNS_ENUMV(PYRA_5);
    case 6: return CGNS_ENUMV(PENTA_6);
    case 5: return CGNS_ENUMV(HEXA_8);
    default: return CGNS_ENUMV(ElementTypeNull);
  }
}

bool is_volume(CGNS_ENUMT(ElementType_t) t) {
  return t == CGNS_ENUMV(TETRA_4) || t == CGNS_ENUMV(PYRA_5) || t == CGNS_ENUMV(PENTA_6) ||
         t == CGNS_ENUMV(HEXA_8);
}

// CGNS SIDS element faces (1-based corner positions, SIDS "Unstructured
// Grid Element Numbering Conventions"), face f of the SIDS = local face f-1.
const std::vector<std::vector<int>>& sids_faces(CGNS_ENUMT(ElementType_t) t) {
  static const std::map<int, std::vector<std::vector<int>>> faces = {
      {CGNS_ENUMV(TETRA_4), {{1, 3, 2}, {1, 2, 4}, {2, 3, 4}, {3, 1, 4}}},
      {CGNS_ENUMV(PYRA_5), {{1, 4, 3, 2}, {1, 2, 5}, {2, 3, 5}, {3, 4, 5}, {4, 1, 5}}},
      {CGNS_ENUMV(PENTA_6), {{1, 2, 5, 4}, {2, 3, 6, 5}, {3, 1, 4, 6}, {1, 3, 2}, {4, 5, 6}}},
      {CGNS_ENUMV(HEXA_8),
       {{1, 4, 3, 2}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 4, 8, 7}, {1, 5, 8, 4}, {5, 6, 7, 8}}},
  };
  return faces.at(int(t));
}

// The paper's child faces, 1-based positions in the interface's node row
// (docs/format.md).
const std::vector<std::vector<int>> kTriChildren = {{1, 4, 6}, {4, 2, 5}, {6, 5, 3}, {4, 5, 6}};
const std::vector<std::vector<int>> kQuadChildren = {{1, 5, 9, 8}, {5, 2, 6, 9}, {8, 9, 7, 4}, {9, 6, 3, 7}};

template <class T>
std::vector<T> sorted(std::vector<T> v) {
  std::sort(v.begin(), v.end());
  return v;
}

struct Section {
  std::string name;
  CGNS_ENUMT(ElementType_t) type;
  cgsize_t start, end;
  int nbndry, parent_flag;
};

struct Bc {
  std::string name;
  CGNS_ENUMT(BCType_t) type;
  CGNS_ENUMT(PointSetType_t) ptset;
  CGNS_ENUMT(GridLocation_t) location;
  std::vector<cgsize_t> points;
};

struct Array {
  std::vector<cgsize_t> dims;
  std::vector<std::int64_t> data;
};

// Everything the tests look at, read through the mid-level library.
struct CgnsFile {
  int cell_dim = 0, phys_dim = 0, nzones = 0;
  CGNS_ENUMT(ZoneType_t) zone_type{};
  cgsize_t size[3]{};
  std::vector<double> xyz;                  // node-major, like Mesh::xyz
  std::vector<Section> sections;            // file order
  std::vector<CGNS_ENUMT(ElementType_t)> elem_type;  // per element number - 1
  std::vector<std::vector<cgsize_t>> elem_nodes;     // per element number - 1, 1-based
  std::vector<Bc> bcs;
  CGNS_ENUMT(GridLocation_t) sol_location{};
  std::string sol_name;
  std::map<std::string, std::vector<std::int64_t>> fields;
  bool has_user_data = false;
  std::map<std::string, Array> arrays;
  std::string description;
};

void read_sections(int fn, CgnsFile& f) {
  int ns;
  CG_ASSERT(cg_nsections(fn, 1, 1, &ns));
  for (int s = 1; s <= ns; ++s) {
    char name[33];
    Section sec;
    CG_ASSERT(cg_section_read(fn, 1, 1, s, name, &sec.type, &sec.start, &sec.end, &sec.nbndry,
                              &sec.parent_flag));
    sec.name = name;
    int npe;
    CG_ASSERT(cg_npe(sec.type, &npe));
    const cgsize_t count = sec.end - sec.start + 1;
    std::vector<cgsize_t> conn(std::size_t(count) * npe);
    CG_ASSERT(cg_elements_read(fn, 1, 1, s, conn.data(), nullptr));
    if (std::size_t(sec.end) > f.elem_type.size()) {
      f.elem_type.resize(sec.end);
      f.elem_nodes.resize(sec.end);
    }
    for (cgsize_t e = 0; e < count; ++e) {
      f.elem_type[sec.start - 1 + e] = sec.type;
      f.elem_nodes[sec.start - 1 + e].assign(conn.begin() + e * npe, conn.begin() + (e + 1) * npe);
    }
    f.sections.push_back(sec);
  }
}

void read_bcs(int fn, CgnsFile& f) {
  int nb;
  CG_ASSERT(cg_nbocos(fn, 1, 1, &nb));
  for (int b = 1; b <= nb; ++b) {
    char name[33];
    Bc bc;
    cgsize_t npnts, normal_size;
    int normal_index[3], ndataset;
    CGNS_ENUMT(DataType_t) normal_type;
    CG_ASSERT(cg_boco_info(fn, 1, 1, b, name, &bc.type, &bc.ptset, &npnts, normal_index, &normal_size,
                           &normal_type, &ndataset));
    bc.name = name;
    bc.points.resize(npnts);
    CG_ASSERT(cg_boco_read(fn, 1, 1, b, bc.points.data(), nullptr));
    CG_ASSERT(cg_boco_gridlocation_read(fn, 1, 1, b, &bc.location));
    f.bcs.push_back(std::move(bc));
  }
}

void read_solution(int fn, CgnsFile& f) {
  int nsols;
  CG_ASSERT(cg_nsols(fn, 1, 1, &nsols));
  ASSERT_EQ(nsols, 1);
  char name[33];
  CG_ASSERT(cg_sol_info(fn, 1, 1, 1, name, &f.sol_location));
  f.sol_name = name;
  int nfields;
  CG_ASSERT(cg_nfields(fn, 1, 1, 1, &nfields));
  for (int i = 1; i <= nfields; ++i) {
    CGNS_ENUMT(DataType_t) type;
    CG_ASSERT(cg_field_info(fn, 1, 1, 1, i, &type, name));
    std::vector<std::int64_t> v(f.size[1]);
    const cgsize_t lo = 1, hi = f.size[1];
    CG_ASSERT(cg_field_read(fn, 1, 1, 1, name, CGNS_ENUMV(LongInteger), &lo, &hi, v.data()));
    f.fields[name] = std::move(v);
  }
}

void read_user_data(int fn, CgnsFile& f) {
  CG_ASSERT(cg_goto(fn, 1, "Zone_t", 1, "end"));
  int nud;
  CG_ASSERT(cg_nuser_data(&nud));
  for (int u = 1; u <= nud; ++u) {
    char name[33];
    CG_ASSERT(cg_user_data_read(u, name));
    f.has_user_data |= std::string(name) == "ImmerseInterfaces";
  }
  if (!f.has_user_data) return;
  CG_ASSERT(cg_goto(fn, 1, "Zone_t", 1, "ImmerseInterfaces", 0, "end"));
  int nd;
  CG_ASSERT(cg_ndescriptors(&nd));
  for (int d = 1; d <= nd; ++d) {
    char name[33];
    char* text = nullptr;
    CG_ASSERT(cg_descriptor_read(d, name, &text));
    f.description += text;
    cg_free(text);
  }
  int na;
  CG_ASSERT(cg_narrays(&na));
  for (int a = 1; a <= na; ++a) {
    char name[33];
    CGNS_ENUMT(DataType_t) type;
    int ndim;
    cgsize_t dims[12];
    CG_ASSERT(cg_array_info(a, name, &type, &ndim, dims));
    Array arr;
    arr.dims.assign(dims, dims + ndim);
    std::size_t n = 1;
    for (cgsize_t d : arr.dims) n *= std::size_t(d);
    arr.data.resize(n);
    CG_ASSERT(cg_array_read_as(a, CGNS_ENUMV(LongInteger), arr.data.data()));
    f.arrays[name] = std::move(arr);
  }
}

void read_cgns(const std::string& path, CgnsFile& f) {
  int fn;
  CG_ASSERT(cg_open(path.c_str(), CG_MODE_READ, &fn));
  struct Closer {
    int fn;
    ~Closer() { cg_close(fn); }
  } closer{fn};
  int nbases;
  CG_ASSERT(cg_nbases(fn, &nbases));
  ASSERT_EQ(nbases, 1);
  char name[33];
  CG_ASSERT(cg_base_read(fn, 1, name, &f.cell_dim, &f.phys_dim));
  CG_ASSERT(cg_nzones(fn, 1, &f.nzones));
  ASSERT_EQ(f.nzones, 1);
  CG_ASSERT(cg_zone_type(fn, 1, 1, &f.zone_type));
  CG_ASSERT(cg_zone_read(fn, 1, 1, name, f.size));
  const cgsize_t lo = 1, hi = f.size[0];
  f.xyz.resize(3 * std::size_t(hi));
  const char* coord[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
  for (int d = 0; d < 3; ++d) {
    std::vector<double> x(hi);
    CG_ASSERT(cg_coord_read(fn, 1, 1, coord[d], CGNS_ENUMV(RealDouble), &lo, &hi, x.data()));
    for (cgsize_t n = 0; n < hi; ++n) f.xyz[3 * n + d] = x[n];
  }
  read_sections(fn, f);
  if (testing::Test::HasFatalFailure()) return;
  read_bcs(fn, f);
  if (testing::Test::HasFatalFailure()) return;
  read_solution(fn, f);
  if (testing::Test::HasFatalFailure()) return;
  read_user_data(fn, f);
}

// The refined demo mesh, written once and read back once.
struct Written {
  RefineResult r;
  CgnsFile f;
  bool read_ok = false;  // read_cgns hit no fatal failure (reported in the first test)
};

const Written& written() {
  static const Written w = [] {
    Written w;
    Mesh m = test::hybrid_mesh();
    RefineOptions opt;
    // Over the prism/hexahedron and the hexahedron/pyramid/tetrahedron
    // junctions, clear of the lateral walls: triangular and quadrilateral
    // master faces on the box's sides.
    opt.boxes.push_back({{0.5, 0.1, 0.1}, {2.5, 0.9, 0.9}, 1});
    w.r = refine(std::move(m), std::span<const BodyTarget>{}, opt);
    const std::string path = testing::TempDir() + "/hybrid.cgns";
    write_cgns(path, w.r.mesh, w.r.interfaces, {"[background]\nmesh = \"hybrid.geo\"\n", "test"});
    read_cgns(path, w.f);
    w.read_ok = !testing::Test::HasFatalFailure();
    return w;
  }();
  return w;
}

// The volume element of each immerse cell, from the file's ImmerseCellIndex.
std::vector<cgsize_t> element_of_cell(const CgnsFile& f, Index ncells) {
  std::vector<cgsize_t> e(ncells, 0);
  const auto it = f.arrays.find("ImmerseCellIndex");
  if (it == f.arrays.end()) return e;
  for (std::size_t i = 0; i < it->second.data.size(); ++i) {
    const std::int64_t c = it->second.data[i];
    if (c >= 0 && c < ncells) e[c] = cgsize_t(i + 1);
  }
  return e;
}

// Sorted 1-based nodes of local face lf (0-based) of element e, from the file.
std::vector<cgsize_t> element_face(const CgnsFile& f, cgsize_t e, int lf) {
  const auto& faces = sids_faces(f.elem_type.at(e - 1));
  std::vector<cgsize_t> v;
  for (int k : faces.at(lf)) v.push_back(f.elem_nodes[e - 1].at(k - 1));
  return v;
}

class CgnsHybrid : public ::testing::Test {
protected:
  void SetUp() override {
    const Written& w = written();
    ASSERT_TRUE(w.read_ok) << "reading the CGNS file back failed";
    m = &w.r.mesh;
    ifs = &w.r.interfaces;
    f = &w.f;
    ASSERT_EQ(f->nzones, 1);
  }
  const Mesh* m = nullptr;
  const Interfaces* ifs = nullptr;
  const CgnsFile* f = nullptr;
};

}  // namespace

TEST_F(CgnsHybrid, MeshHasEverythingTheWriterHandles) {
  std::set<CellType> types(m->type.begin(), m->type.end());
  EXPECT_EQ(types.size(), 4u);
  std::set<int> face_sizes;
  for (std::size_t i = 0; i < m->boundary.size(); ++i) {
    Index fn[4];
    face_sizes.insert(face_nodes(*m, m->boundary.cell[i], m->boundary.face[i], fn));
  }
  EXPECT_EQ(face_sizes, (std::set<int>{3, 4}));
  EXPECT_GT(ifs->tri4tri.size(), 0u);
  EXPECT_GT(ifs->quad4quad.size(), 0u);
  std::set<std::int8_t> levels(m->level.begin(), m->level.end());
  EXPECT_EQ(levels, (std::set<std::int8_t>{0, 1}));
}

TEST_F(CgnsHybrid, BaseZoneAndCoordinates) {
  EXPECT_EQ(f->cell_dim, 3);
  EXPECT_EQ(f->phys_dim, 3);
  EXPECT_EQ(f->zone_type, CGNS_ENUMV(Unstructured));
  EXPECT_EQ(f->size[0], m->num_nodes());
  EXPECT_EQ(f->size[1], m->num_cells());
  EXPECT_EQ(f->size[2], 0);
  EXPECT_EQ(f->xyz, std::vector<double>(m->xyz.begin(), m->xyz.end()));  // bitwise: RealDouble all the way
}

TEST_F(CgnsHybrid, SectionsAreOrderedAndNumberedContinuously) {
  const std::vector<CGNS_ENUMT(ElementType_t)> order = {
      CGNS_ENUMV(TETRA_4), CGNS_ENUMV(PYRA_5), CGNS_ENUMV(PENTA_6),
      CGNS_ENUMV(HEXA_8),  CGNS_ENUMV(TRI_3),  CGNS_ENUMV(QUAD_4)};
  std::vector<CGNS_ENUMT(ElementType_t)> types;
  cgsize_t next = 1;
  for (const Section& s : f->sections) {
    types.push_back(s.type);
    EXPECT_EQ(s.start, next) << s.name;
    EXPECT_GE(s.end, s.start) << s.name;
    EXPECT_EQ(s.nbndry, 0) << s.name;
    next = s.end + 1;
  }
  EXPECT_EQ(types, order);  // every type is present in this mesh, so all six sections
  EXPECT_EQ(next - 1, m->num_cells() + Index(m->boundary.size()));
  // Volume elements are exactly 1..C, so the cell-centred fields index them.
  for (std::size_t e = 0; e < f->elem_type.size(); ++e)
    ASSERT_EQ(is_volume(f->elem_type[e]), Index(e) < m->num_cells()) << "element " << e + 1;
}

TEST_F(CgnsHybrid, EveryCellComesBackThroughTheCellIndex) {
  ASSERT_TRUE(f->has_user_data);
  ASSERT_TRUE(f->arrays.count("ImmerseCellIndex"));
  const Array& idx = f->arrays.at("ImmerseCellIndex");
  EXPECT_EQ(idx.dims, std::vector<cgsize_t>{cgsize_t(m->num_cells())});
  std::vector<std::int64_t> perm = sorted(idx.data);
  for (std::size_t i = 0; i < perm.size(); ++i) ASSERT_EQ(perm[i], std::int64_t(i)) << "not a permutation";
  const auto elem = element_of_cell(*f, m->num_cells());
  for (Index c = 0; c < m->num_cells(); ++c) {
    const cgsize_t e = elem[c];
    ASSERT_EQ(f->elem_type.at(e - 1), cgns_type_of_gmsh(shape(m->type[c]).gmsh_type)) << "cell " << c;
    std::vector<cgsize_t> want;
    for (Index n : m->cell_nodes(c)) want.push_back(cgsize_t(n + 1));
    ASSERT_EQ(f->elem_nodes[e - 1], want) << "cell " << c;
  }
}

TEST_F(CgnsHybrid, BoundaryConditionsMatchThePatches) {
  const cgsize_t nc = cgsize_t(m->num_cells());
  // Native boundary faces per tag as sorted 1-based node sets (a multiset).
  std::map<std::int32_t, std::multiset<std::vector<cgsize_t>>> native;
  for (std::size_t i = 0; i < m->boundary.size(); ++i) {
    Index fn[4];
    const int n = face_nodes(*m, m->boundary.cell[i], m->boundary.face[i], fn);
    std::vector<cgsize_t> v;
    for (int k = 0; k < n; ++k) v.push_back(cgsize_t(fn[k] + 1));
    native[m->boundary.tag[i]].insert(sorted(v));
  }
  std::map<std::string, std::int32_t> tag_of;
  for (const Patch& p : m->patches) tag_of[p.name] = p.tag;
  std::set<std::string> seen;
  std::vector<int> uses(m->boundary.size(), 0);
  for (const Bc& bc : f->bcs) {
    SCOPED_TRACE(bc.name);
    ASSERT_TRUE(tag_of.count(bc.name)) << "BC named after no patch";
    EXPECT_TRUE(seen.insert(bc.name).second) << "two BCs for one patch";
    EXPECT_EQ(bc.ptset, CGNS_ENUMV(PointList));
    EXPECT_EQ(bc.location, CGNS_ENUMV(FaceCenter));
    EXPECT_EQ(bc.type, bc.name == "walls" ? CGNS_ENUMV(BCWall) : CGNS_ENUMV(BCTypeUserDefined));
    std::multiset<std::vector<cgsize_t>> got;
    for (cgsize_t e : bc.points) {
      ASSERT_GT(e, nc);
      ASSERT_LE(e, cgsize_t(f->elem_type.size()));
      EXPECT_FALSE(is_volume(f->elem_type[e - 1]));
      ++uses[e - nc - 1];
      got.insert(sorted(f->elem_nodes[e - 1]));
    }
    EXPECT_EQ(got, native[tag_of[bc.name]]);
  }
  // Every patch with faces has its BC, and each boundary element is in one.
  for (const auto& [tag, faces] : native) {
    bool found = false;
    for (const Patch& p : m->patches) found |= p.tag == tag && seen.count(p.name);
    EXPECT_TRUE(found) << "no BC for tag " << tag;
  }
  for (std::size_t i = 0; i < uses.size(); ++i) ASSERT_EQ(uses[i], 1) << "element " << nc + 1 + Index(i);
}

TEST_F(CgnsHybrid, CellDataHoldsLevelAndRootByElement) {
  EXPECT_EQ(f->sol_location, CGNS_ENUMV(CellCenter));
  ASSERT_TRUE(f->fields.count("level"));
  ASSERT_TRUE(f->fields.count("root"));
  const auto elem = element_of_cell(*f, m->num_cells());
  for (Index c = 0; c < m->num_cells(); ++c) {
    ASSERT_EQ(f->fields.at("level")[elem[c] - 1], m->level[c]) << "cell " << c;
    ASSERT_EQ(f->fields.at("root")[elem[c] - 1], m->root_tag(c)) << "cell " << c;
  }
}

namespace {

// One interface kind: the file's tables equal the native one, converted
// (cell -> element number, node id + 1), and obey the CGNS face numbering:
// the master's face has corners n1.., each slave's face the child's corners.
void check_table(const CgnsFile& f, const Mesh& m, const InterfaceTable& t, const std::string& prefix,
                 int k, const std::vector<std::vector<int>>& children) {
  SCOPED_TRACE(prefix);
  const cgsize_t n = cgsize_t(t.size());
  ASSERT_GT(n, 0);
  ASSERT_TRUE(f.arrays.count(prefix + "_Master"));
  ASSERT_TRUE(f.arrays.count(prefix + "_Nodes"));
  ASSERT_TRUE(f.arrays.count(prefix + "_Slaves"));
  const Array& master = f.arrays.at(prefix + "_Master");
  const Array& nodes = f.arrays.at(prefix + "_Nodes");
  const Array& slaves = f.arrays.at(prefix + "_Slaves");
  EXPECT_EQ(master.dims, (std::vector<cgsize_t>{2, n}));
  EXPECT_EQ(nodes.dims, (std::vector<cgsize_t>{cgsize_t(k), n}));
  EXPECT_EQ(slaves.dims, (std::vector<cgsize_t>{2, 4, n}));
  ASSERT_EQ(master.data.size(), 2 * t.master.size());
  ASSERT_EQ(nodes.data.size(), t.nodes.size());
  ASSERT_EQ(slaves.data.size(), 2 * t.slaves.size());
  const auto elem = element_of_cell(f, m.num_cells());
  auto same_pairs = [&](const std::vector<std::int64_t>& got, std::span<const RowFace> want) {
    for (std::size_t i = 0; i < want.size(); ++i) {
      ASSERT_EQ(got[2 * i], elem[cf_cell(want[i])]) << "row entry " << i;
      ASSERT_EQ(got[2 * i + 1], cf_face(want[i])) << "row entry " << i;
    }
  };
  same_pairs(master.data, t.master);
  same_pairs(slaves.data, t.slaves);
  for (std::size_t i = 0; i < t.nodes.size(); ++i) ASSERT_EQ(nodes.data[i], t.nodes[i] + 1) << i;

  const int corners = k == 6 ? 3 : 4;
  for (cgsize_t r = 0; r < n; ++r) {
    const std::int64_t* row = nodes.data.data() + r * k;
    const auto mface = element_face(f, cgsize_t(master.data[2 * r]), int(master.data[2 * r + 1]));
    ASSERT_EQ(mface, std::vector<cgsize_t>(row, row + corners)) << "master of row " << r;
    for (int s = 0; s < 4; ++s) {
      const std::int64_t* sl = slaves.data.data() + (r * 4 + s) * 2;
      std::vector<cgsize_t> want;
      for (int p : children[s]) want.push_back(cgsize_t(row[p - 1]));
      ASSERT_EQ(sorted(element_face(f, cgsize_t(sl[0]), int(sl[1]))), sorted(want))
          << "slave " << s << " of row " << r;
    }
  }
}

}  // namespace

TEST_F(CgnsHybrid, InterfaceTablesMatchTheNativeOnes) {
  check_table(*f, *m, ifs->tri4tri, "Tri4Tri", 6, kTriChildren);
  check_table(*f, *m, ifs->quad4quad, "Quad4Quad", 9, kQuadChildren);
  for (const auto& [name, arr] : f->arrays)
    EXPECT_NE(f->description.find(name), std::string::npos) << name << " is not described";
}

TEST(Cgns, EmptyTablesAreLeftOut) {
  // An unrefined box: no interfaces, only hexahedra and quadrilaterals.
  const Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {2, 2, 2}});
  const std::string path = testing::TempDir() + "/plain.cgns";
  write_cgns(path, m, Interfaces{}, {"", "test"});
  CgnsFile f;
  read_cgns(path, f);
  ASSERT_FALSE(HasFatalFailure());
  ASSERT_EQ(f.sections.size(), 2u);
  EXPECT_EQ(f.sections[0].type, CGNS_ENUMV(HEXA_8));
  EXPECT_EQ(f.sections[1].type, CGNS_ENUMV(QUAD_4));
  EXPECT_EQ(f.sections[1].start, 9);
  EXPECT_EQ(f.sections[1].end, 8 + 24);
  ASSERT_TRUE(f.has_user_data);
  std::vector<std::string> names;
  for (const auto& [name, arr] : f.arrays) names.push_back(name);
  EXPECT_EQ(names, std::vector<std::string>{"ImmerseCellIndex"});
  EXPECT_EQ(f.bcs.size(), 6u);
}

TEST(Cgns, MissingDirectoryIsAnOutputErrorAndLeavesNoFile) {
  const std::string dir = testing::TempDir() + "/no-such-dir";
  fs::remove_all(dir);
  const std::string path = dir + "/x.cgns";
  const Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {1, 1, 1}});
  EXPECT_THROW(write_cgns(path, m, Interfaces{}, {"", "test"}), OutputError);
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(dir));
}

TEST(Cgns, FailureMidWriteKeepsThePreviousFileAndNoTemporary) {
  // A BC name over CGNS's 32 characters makes the library fail after the
  // file, zone and sections are written.
  Mesh m = make_cartesian({{0, 0, 0}, {1, 1, 1}, {1, 1, 1}});
  ASSERT_FALSE(m.patches.empty());
  m.patches[0].name = std::string(40, 'x');
  const std::string dir = testing::TempDir() + "/cgns-fail";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string path = dir + "/mesh.cgns";
  std::ofstream(path) << "previous";
  try {
    write_cgns(path, m, Interfaces{}, {"", "test"});
    ADD_FAILURE() << "no error";
  } catch (const OutputError& e) {
    EXPECT_NE(std::string(e.what()).find("CGNS: "), std::string::npos) << e.what();
  }
  std::ifstream in(path);
  std::string s;
  in >> s;
  EXPECT_EQ(s, "previous");
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"mesh.cgns"});
  fs::remove_all(dir);
}
