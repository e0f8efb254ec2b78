// Output formats other than the native file. The format follows the path:
//   *.h5 native, *.fsdm.h5 FSDM, *.cgns CGNS, *.msh Gmsh MSH 4.1,
//   a path ending in polyMesh: an OpenFOAM polyMesh directory.
// Every writer writes to a temporary beside the target and renames it when
// complete (io/atomic_file.hpp).
#pragma once
#include <string>

#include "io/native_h5.hpp"
#include "refine/midpoints.hpp"

namespace immerse {
struct Adjacency;
}

namespace immerse {

enum class Format { Native, Fsdm, Cgns, Msh, PolyMesh };

// The format a path asks for; InputError for a path that names none.
Format format_from_path(const std::string& path);
// "native", "fsdm", "cgns", "msh", "polymesh".
const char* format_name(Format f);
// Parses a --format / output.format value; InputError when unknown.
Format parse_format(const std::string& name);

// Throws OutputError now if `path` could not be written as `f` later (a
// missing or read-only folder, a directory in the way of a file).
void check_output_path(const std::string& path, Format f);

// FSDM HDF5 (FlowSimulator data manager layout, as ONERA's Cassiopee reads
// it), with immerse's interface tables and levels as extra datasets.
// `mask` (may be null) adds the mask, distance and solid fraction.
void write_fsdm(const std::string& path, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta,
                const Mask* mask = nullptr);

// CGNS: one unstructured zone, one section per element type, boundary
// sections with a BC per patch, levels as cell-centred FlowSolution, the
// interface tables as UserDefinedData.
// `mask` (may be null) adds inside, body, distance (and solid fraction) fields.
void write_cgns(const std::string& path, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta,
                const Mask* mask = nullptr);

// Gmsh MSH 4.1 through the Gmsh SDK: cells, boundary faces with their
// physical groups, the level as element data. MSH has no hanging nodes.
void write_msh(const std::string& path, const Mesh& m, const Interfaces& ifs, const NativeMeta& meta);

// OpenFOAM polyMesh directory with exact hanging nodes: a coarse cell owns
// the 4 sub-faces of a master face, and every face lists the mid-edge nodes
// of its split edges, so every cell is closed.
// With a mask, one cellZone per body (named after it) holds the cells whose
// centre lies inside that body.
// `adj`: the refinement's adjacency, if kept (else found from the mesh).
void write_polymesh(const std::string& dir, const Mesh& m, const Interfaces& ifs,
                    const Midpoints& mids, const NativeMeta& meta, const Mask* mask = nullptr,
                    const std::vector<std::string>& body_names = {}, const Adjacency* adj = nullptr);

}  // namespace immerse
