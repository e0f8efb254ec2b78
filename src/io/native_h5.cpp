#include "io/native_h5.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/h5_util.hpp"

namespace immerse {
namespace {

using h5::Handle;

// Datasets that VTKHDF holds exactly as the native layout does are hard
// links to the native ones (one object, two names): the file stays small and
// ParaView reads them like any dataset.
void link(hid_t file, const char* from, hid_t group, const char* name) {
  h5::check(H5Lcreate_hard(file, from, group, name, H5P_DEFAULT, H5P_DEFAULT), name);
}

void write_vtkhdf(hid_t file, const Mesh& m, const Mask* mask) {
  Handle g = h5::create_group(file, "VTKHDF");
  h5::attr_int64(g, "Version", {1, 0});
  h5::attr_string(g, "Type", "UnstructuredGrid");
  const Index nc = m.num_cells();
  std::vector<std::uint8_t> types(nc);
  bool same_order = true;  // only the wedge differs between Gmsh and VTK
  for (Index c = 0; c < nc; ++c) {
    types[c] = shape(m.type[c]).vtk_type;
    same_order &= m.type[c] != CellType::Prism;
  }
  h5::write(g, "NumberOfPoints", std::vector<Index>{m.num_nodes()});
  h5::write(g, "NumberOfCells", std::vector<Index>{nc});
  h5::write(g, "NumberOfConnectivityIds", std::vector<Index>{Index(m.nodes.size())});
  link(file, "/nodes/xyz", g, "Points");
  if (same_order) {
    link(file, "/cells/nodes", g, "Connectivity");
  } else {
    // In slabs: a copy of all of it took 290 MB for the hybrid case's 6.7 M
    // cells, the run's peak.
    h5::write_int64_slabs(g, "Connectivity", {hsize_t(m.nodes.size())},
                          [&](hsize_t first, hsize_t count, std::int64_t* out) {
                            Index c = Index(std::upper_bound(m.offsets.begin(), m.offsets.end(), Index(first)) -
                                            m.offsets.begin()) - 1;
                            for (Index j = Index(first); j < Index(first + count); ++j) {
                              while (m.offsets[c + 1] <= j) ++c;
                              const Index k = j - m.offsets[c];
                              *out++ = m.nodes[m.offsets[c] + shape(m.type[c]).vtk_order[k]];
                            }
                          });
  }
  link(file, "/cells/offsets", g, "Offsets");
  h5::write(g, "Types", types);
  Handle cd = h5::create_group(g, "CellData");
  link(file, "/cells/level", cd, "level");
  link(file, "/cells/root", cd, "root");
  if (mask) {
    Handle pd = h5::create_group(g, "PointData");
    for (const char* a : {"inside", "body", "distance"}) {
      if (std::string(a) == "distance" && mask->cell_distance.empty()) continue;
      link(file, (std::string("/cells/") + a).c_str(), cd, a);
      link(file, (std::string("/nodes/") + a).c_str(), pd, a);
    }
    if (!mask->solid_fraction.empty()) link(file, "/cells/solid_fraction", cd, "solid_fraction");
  }
}

// The mesh's own datasets: everything but the mask's and the VTKHDF group
// (which links both), so that they can be written before the mask exists.
void write_mesh(hid_t file, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta) {
  const Index nc = m.num_cells();
  h5::attr_string(file, "format", "immerse");
  h5::attr_int64(file, "version", {1});
  h5::attr_string(file, "tool_version", meta.tool_version);
  h5::attr_int64(file, "num_nodes", {m.num_nodes()});
  h5::attr_int64(file, "num_cells", {nc});
  h5::attr_int64(file, "num_boundary_faces", {Index(m.boundary.size())});
  h5::attr_int64(file, "num_tri4tri", {Index(ifs.tri4tri.size())});
  h5::attr_int64(file, "num_quad4quad", {Index(ifs.quad4quad.size())});
  h5::attr_int64(file, "num_quad2quad", {Index(ifs.quad2quad.size())});
  h5::attr_string(file, "config", meta.config_toml);

  {
    Handle g = h5::create_group(file, "nodes");
    h5::write(g, "xyz", m.xyz, {hsize_t(m.num_nodes()), 3});
  }
  {
    Handle g = h5::create_group(file, "cells");
    std::vector<std::uint8_t> type(nc);
    for (Index c = 0; c < nc; ++c) type[c] = shape(m.type[c]).gmsh_type;
    h5::write(g, "type", type);
    h5::write_int64(g, "offsets", m.offsets);
    h5::write_int64(g, "nodes", m.nodes);
    h5::write(g, "level", m.level);
    h5::write_root_tags(g, "root", m);
  }
  {
    const Boundary& b = m.boundary;
    Handle g = h5::create_group(file, "boundary");
    std::vector<std::uint8_t> type(b.size());
    std::vector<Index> offsets{0}, nodes;
    Index fn[4];
    for (std::size_t i = 0; i < b.size(); ++i) {
      const int n = face_nodes(m, b.cell[i], b.face[i], fn);
      type[i] = n == 3 ? 2 : 3;
      nodes.insert(nodes.end(), fn, fn + n);
      offsets.push_back(Index(nodes.size()));
    }
    h5::write(g, "type", type);
    h5::write(g, "offsets", offsets);
    h5::write(g, "nodes", nodes);
    h5::write(g, "tag", b.tag);
    h5::write(g, "cell", b.cell);
    h5::write(g, "face", b.face);
    h5::write_patches(g, "patch_tag", "patch_name", m.patches);
  }
  {
    Handle g = h5::create_group(file, "interfaces");
    h5::write_interface_table(g, "tri4tri", ifs.tri4tri);
    h5::write_interface_table(g, "quad4quad", ifs.quad4quad);
    if (ifs.quad2quad.size()) h5::write_interface_table(g, "quad2quad", ifs.quad2quad);  // in-plane refinement only
  }
}

// The mask's datasets, beside the mesh's in /nodes and /cells.
void write_mask(hid_t file, const Mask& mask) {
  {
    Handle g = h5::open_group(file, "nodes");
    h5::write(g, "inside", mask.node_inside);
    h5::write(g, "body", mask.node_body);
    if (!mask.node_distance.empty()) h5::write(g, "distance", mask.node_distance);
  }
  {
    Handle g = h5::open_group(file, "cells");
    h5::write(g, "inside", mask.cell_inside);
    h5::write(g, "body", mask.cell_body);
    if (!mask.cell_distance.empty()) h5::write(g, "distance", mask.cell_distance);
    if (!mask.solid_fraction.empty()) h5::write(g, "solid_fraction", mask.solid_fraction);
  }
}

// deferred: the mask comes later (from another thread's computation), so
// the mesh's pages are sent to the disk first, while it is computed: the
// commit's fsync is then left with the mask's. (Not durable: no flush at all.)
void write_native(const std::string& path, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta,
                  const std::function<const Mask*()>& mask, bool deferred, const std::function<void()>& mesh_written) {
  AtomicFile out(path, "", meta.durable);
  try {
    h5::write_file(out.temp_path(), [&](hid_t file) {
      write_mesh(file, m, ifs, meta);
      if (deferred && meta.durable) {
        h5::check(H5Fflush(file, H5F_SCOPE_LOCAL), "flush");
        flush_to_disk(out.temp_path(), true);  // a failure is left to the commit's fsync to report
      }
      if (mesh_written) mesh_written();
      const Mask* k = mask();  // may wait for the mask; throws if it failed
      if (k) write_mask(file, *k);
      write_vtkhdf(file, m, k);
    });
  } catch (const std::runtime_error& e) {
    throw OutputError(path, e.what());
  }
  out.commit();
}

}  // namespace

void write_native_h5(const std::string& path, const Mesh& m, const Interfaces& ifs,
                     const NativeMeta& meta, const Mask* mask) {
  write_native(path, m, ifs, meta, [mask] { return mask; }, false, {});
}

void write_native_h5(const std::string& path, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta,
                     const std::function<const Mask*()>& mask, const std::function<void()>& mesh_written) {
  write_native(path, m, ifs, meta, mask, true, mesh_written);
}

NativeSummary read_native_summary(const std::string& path) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path, "not an HDF5 file (or cannot be read)");
  Handle file(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) throw InputError(path, "cannot open HDF5 file");
  NativeSummary s;
  try {
    if (H5Aexists(file, "format") <= 0 || h5::read_attr_string(file, "format") != "immerse")
      throw InputError(path, "not an immerse file (attribute format is not \"immerse\")");
    s.version = h5::read_attr_int64(file, "version");
    if (s.version != 1) throw InputError(path, "unsupported immerse format version " + std::to_string(s.version));
    s.config_toml = h5::read_attr_string(file, "config");
    Handle nodes = h5::open_group(file, "nodes");
    std::vector<hsize_t> d;
    h5::read<double>(nodes, "xyz", &d);
    if (d.size() != 2 || d[1] != 3) throw InputError(path, "/nodes/xyz is not [n,3]");
    s.nodes = std::int64_t(d[0]);
    Handle cells = h5::open_group(file, "cells");
    const auto type = h5::read<std::uint8_t>(cells, "type");
    const auto level = h5::read<std::int8_t>(cells, "level");
    if (type.size() != level.size()) throw InputError(path, "/cells/type and /cells/level differ in length");
    s.cells = std::int64_t(type.size());
    for (std::size_t i = 0; i < type.size(); ++i) ++s.cells_by_type_level[{type[i], level[i]}];
    Handle b = h5::open_group(file, "boundary");
    const auto tag = h5::read<std::int32_t>(b, "tag");
    s.boundary_faces = std::int64_t(tag.size());
    const auto ptag = h5::read<std::int32_t>(b, "patch_tag");
    const auto pname = h5::read_strings(b, "patch_name");
    if (ptag.size() != pname.size()) throw InputError(path, "patch tags and names differ in length");
    for (std::size_t i = 0; i < ptag.size(); ++i) s.patches[ptag[i]] = {pname[i], 0};
    for (std::int32_t t : tag) ++s.patches[t].second;
    Handle ifs = h5::open_group(file, "interfaces");
    for (auto [kind, count] : {std::pair{"tri4tri", &s.tri4tri}, std::pair{"quad4quad", &s.quad4quad},
                               std::pair{"quad2quad", &s.quad2quad}}) {
      if (H5Lexists(ifs, kind, H5P_DEFAULT) <= 0) continue;  // quad2quad: in-plane refinement only
      Handle g = h5::open_group(ifs, kind);
      h5::read<std::int64_t>(g, "master", &d);
      *count = d.empty() ? 0 : std::int64_t(d[0]);
    }
  } catch (const InputError&) {
    throw;
  } catch (const std::runtime_error& e) {
    throw InputError(path, e.what());
  }
  return s;
}

}  // namespace immerse
