#include "io/gmsh_module.hpp"

#include <dlfcn.h>

#include <filesystem>
#include <mutex>

#include "core/big_blocks.hpp"
#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "io/writers.hpp"

namespace immerse {
namespace {

constexpr const char* kModuleName = "libimmerse_gmsh.so";

struct Loaded {
  const GmshModuleApi* api = nullptr;
  std::string error;
};

Loaded load() {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  std::string errors;
  // Beside the executable first (an installed or copied build), then where
  // the build put it (tests and tools in other folders of the build tree).
  for (const std::string& p : {ec ? std::string() : (exe.parent_path() / kModuleName).string(),
                                std::string(IMMERSE_GMSH_MODULE_PATH)}) {
    if (p.empty() || !fs::exists(p, ec)) continue;
    void* h = dlopen(p.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (!h) {
      errors += std::string(errors.empty() ? "" : "; ") + dlerror();
      continue;
    }
    using Entry = const GmshModuleApi* (*)();
    auto entry = reinterpret_cast<Entry>(dlsym(h, "immerse_gmsh_module_api"));
    const GmshModuleApi* api = entry ? entry() : nullptr;
    if (api && api->version == kGmshModuleVersion) {
      api->use_pool(&big_allocate, &big_free);
      return {api, ""};
    }
    errors += std::string(errors.empty() ? "" : "; ") + p + " is not this version's module";
  }
  return {nullptr, errors.empty() ? std::string(kModuleName) + " not found beside the executable" : errors};
}

}  // namespace

const GmshModuleApi& gmsh_module(const std::string& for_file) {
  static const Loaded loaded = load();  // once per process, thread-safe
  if (!loaded.api) throw InputError(for_file, "the Gmsh SDK module did not load: " + loaded.error);
  return *loaded.api;
}

// The checks that need no Gmsh come first: a missing file or a wrong
// extension does not load the SDK.
Mesh read_gmsh(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) throw InputError(path, "cannot open file");
  const std::string ext = fs::path(path).extension().string();
  if (ext != ".msh" && ext != ".geo")
    throw InputError(path, "unknown mesh format '" + ext + "' (expected .msh or .geo)");
  Mesh m;
  RawBoundary raw;
  gmsh_module(path).read(path, m, raw);
  check_input_mesh(m, raw, path);
  return m;
}

void write_msh(const std::string& path, const Mesh& m, const Interfaces&, const NativeMeta& meta) {
  const GmshModuleApi& gmsh = gmsh_module(path);
  AtomicFile out(path, ".msh", meta.durable);
  gmsh.write(out.temp_path(), path, m);
  std::error_code ec;
  if (!std::filesystem::is_regular_file(out.temp_path(), ec) || std::filesystem::file_size(out.temp_path(), ec) == 0)
    throw OutputError(path, "Gmsh wrote no file");
  out.commit();
}

}  // namespace immerse
