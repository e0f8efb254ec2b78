// mesh_geo IN.geo OUT.msh: meshes a .geo in 3D with the Gmsh SDK and writes
// the mesh. A process of its own per mesh, because the Gmsh 4.8 SDK aborts
// when a geometry is meshed a second time in one process.
#include <gmsh.h>

#include <cstdio>
#include <exception>

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: mesh_geo IN.geo OUT.msh\n");
    return 2;
  }
  try {
    gmsh::initialize(0, nullptr, false);
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::open(argv[1]);
    gmsh::model::mesh::generate(3);
    gmsh::write(argv[2]);
    gmsh::finalize();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mesh_geo: %s: %s\n", argv[1], e.what());
    return 1;
  } catch (...) {
    std::fprintf(stderr, "mesh_geo: %s: Gmsh failed\n", argv[1]);
    return 1;
  }
  return 0;
}
