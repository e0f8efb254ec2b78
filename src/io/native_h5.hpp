// The native output: one HDF5 file holding immerse's own layout (nodes,
// cells, boundary, interfaces; docs/format.md) and a /VTKHDF group with the
// same cells, so ParaView opens the file as it is.
#pragma once
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "geometry/mask.hpp"
#include "refine/interfaces.hpp"

namespace immerse {

struct NativeMeta {
  std::string config_toml;   // the configuration used, as TOML text
  std::string tool_version;
  // Every writer flushes its file to the disk before the rename (fsync), so
  // that a power loss cannot leave a truncated file under the final name.
  // Off (output.sync = false): a failed or killed run still leaves the
  // previous file or none, but after a power loss or an OS crash the path
  // may hold a truncated one. For an optimizer's scratch meshes, read once
  // and replaced, where the flush is a few per cent of a re-mesh.
  bool durable = true;
};

// `mask` (may be null) adds /cells/inside, /cells/body, /cells/distance and
// the same under /nodes, and as cell and point data in /VTKHDF.
void write_native_h5(const std::string& path, const Mesh& m, const Interfaces& ifs,
                     const NativeMeta& meta, const Mask* mask = nullptr);
// The same file, with the mask asked for only once the mesh's datasets are
// written: the command writes those beside the mask's computation (they are
// most of the file). mesh_written (may be empty) is called then, from the
// writing thread, and mask() next, which may wait for the mask and returns
// it (null: none); if it throws, nothing is left at `path`.
void write_native_h5(const std::string& path, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta,
                     const std::function<const Mask*()>& mask, const std::function<void()>& mesh_written = {});

// What `immerse info` prints: read back from a written file.
struct NativeSummary {
  std::int64_t version = 0;
  std::int64_t nodes = 0, cells = 0, boundary_faces = 0, tri4tri = 0, quad4quad = 0, quad2quad = 0;
  std::map<std::pair<int, int>, std::int64_t> cells_by_type_level;  // (gmsh type, level)
  std::map<std::int32_t, std::pair<std::string, std::int64_t>> patches;  // tag -> name, faces
  std::string config_toml;
};
NativeSummary read_native_summary(const std::string& path);

}  // namespace immerse
