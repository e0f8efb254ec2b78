// mesh_geo IN.geo OUT.msh: meshes a .geo in 3D with the Gmsh SDK and writes
// the mesh. A process of its own per mesh, because the Gmsh 4.8 SDK aborts
// when a geometry is meshed a second time in one process. Exit 3 when Gmsh
// made two volume elements on the same nodes (4.8 does, now and then): the
// mesh is invalid and the caller tries another seed.
#include <gmsh.h>

#include <algorithm>
#include <cstdio>
#include <exception>
#include <set>
#include <vector>

static bool has_duplicate_elements() {
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> tags, nodes;
  gmsh::model::mesh::getElements(types, tags, nodes, 3);
  std::set<std::vector<std::size_t>> seen;
  for (std::size_t t = 0; t < types.size(); ++t) {
    const std::size_t n = nodes[t].size() / tags[t].size();
    for (std::size_t e = 0; e < tags[t].size(); ++e) {
      std::vector<std::size_t> key(nodes[t].begin() + e * n, nodes[t].begin() + (e + 1) * n);
      std::sort(key.begin(), key.end());
      if (!seen.insert(key).second) return true;
    }
  }
  return false;
}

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
    if (has_duplicate_elements()) {
      std::fprintf(stderr, "mesh_geo: %s: duplicate elements\n", argv[1]);
      return 3;
    }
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
