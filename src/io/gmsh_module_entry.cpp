// The Gmsh module's entry point (gmsh_module.hpp).
#include "io/gmsh_module.hpp"

namespace immerse {

void read_gmsh_raw(const std::string& path, Mesh& m, RawBoundary& raw);
void write_msh_temp(const std::string& temp_path, const std::string& path, const Mesh& m);

}  // namespace immerse

extern "C" __attribute__((visibility("default"))) const immerse::GmshModuleApi* immerse_gmsh_module_api() {
  static const immerse::GmshModuleApi api{immerse::kGmshModuleVersion, &immerse::read_gmsh_raw,
                                          &immerse::write_msh_temp};
  return &api;
}
