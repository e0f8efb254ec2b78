// The Gmsh module's entry point (gmsh_module.hpp).
#include "io/gmsh_module.hpp"

#include "core/big_blocks.hpp"

namespace immerse {

void read_gmsh_raw(const std::string& path, Mesh& m, RawBoundary& raw);
void write_msh_temp(const std::string& temp_path, const std::string& path, const Mesh& m);

// The module's large blocks come from the executable's pool: it frees
// what the module allocates (use_pool, called by the loader before any read).
namespace {
void* (*pool_allocate)(std::size_t) = nullptr;
void (*pool_free)(void*, std::size_t) noexcept = nullptr;
void use_pool(void* (*allocate)(std::size_t), void (*free)(void*, std::size_t) noexcept) {
  pool_allocate = allocate;
  pool_free = free;
}
}  // namespace

void* big_allocate(std::size_t bytes) { return pool_allocate(bytes); }
void big_free(void* p, std::size_t bytes) noexcept { pool_free(p, bytes); }

}  // namespace immerse

extern "C" __attribute__((visibility("default"))) const immerse::GmshModuleApi* immerse_gmsh_module_api() {
  static const immerse::GmshModuleApi api{immerse::kGmshModuleVersion, &immerse::read_gmsh_raw,
                                          &immerse::write_msh_temp, &immerse::use_pool};
  return &api;
}
