// The Gmsh SDK is loaded on first use, from a module of its own
// (libimmerse_gmsh.so: gmsh_reader.cpp, msh_writer.cpp). Linked into the
// executable, libgmsh and the hundred libraries it pulls in (OpenCASCADE,
// FLTK, X11) cost about 150 ms of dynamic loading at every start, twice with
// the malloc re-exec, in runs that never touch a .msh file (the built-in
// box, .h5 outputs). Only this file's loader and the module see the SDK.
#pragma once
#include <cstddef>
#include <string>

#include "io/mesh_input.hpp"

namespace immerse {

struct GmshModuleApi {
  int version;  // kGmshModuleVersion: the module and the executable must match
  // The cells, nodes, patches and boundary elements of a .msh or .geo file,
  // as Gmsh holds them (unchecked). Throws InputError naming `path`.
  void (*read)(const std::string& path, Mesh& m, RawBoundary& raw);
  // Writes `m` as MSH 4.1 to `temp_path` (the AtomicFile's temporary of
  // `path`, which error messages name). Throws OutputError.
  void (*write)(const std::string& temp_path, const std::string& path, const Mesh& m);
  // Hands the module the executable's pool of large blocks
  // (core/big_blocks.hpp), called once on loading: the arrays of the mesh
  // the module fills are freed by the executable, and one pool must keep
  // them.
  void (*use_pool)(void* (*allocate)(std::size_t), void (*free)(void*, std::size_t) noexcept);
};
// Bump on any change to the API; the element sizes of what crosses it are
// folded in, so that a module built from other sources is refused, not run.
inline constexpr int kGmshModuleVersion =
    3 * 1000000 + int(sizeof(Index)) * 10000 + int(sizeof(NodeId)) * 1000 + int(sizeof(Offset)) * 100 +
    int(sizeof(Mesh)) % 100;

// The module's one exported symbol.
extern "C" const GmshModuleApi* immerse_gmsh_module_api();

// Loads the module once (beside the executable, else where it was built);
// throws InputError naming `for_file` when it cannot be loaded.
const GmshModuleApi& gmsh_module(const std::string& for_file);

}  // namespace immerse
