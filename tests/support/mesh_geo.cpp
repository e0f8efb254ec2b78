// mesh_geo IN.geo OUT.msh: meshes a .geo in 3D with the Gmsh SDK and writes
// the mesh. A process of its own per mesh, because the Gmsh 4.8 SDK aborts
// when a geometry is meshed a second time in one process. Exit 3 when Gmsh
// made an invalid mesh, as 4.8 does now and then: two volume elements on the
// same nodes, or two on the same side of the face they share (tangled). The
// caller then tries another point size.
#include <gmsh.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <exception>
#include <map>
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

// Gmsh's local faces of the linear volume elements (types 4 tet, 5 hex,
// 6 prism, 7 pyramid).
static const std::vector<std::vector<int>>& faces_of(int type) {
  static const std::map<int, std::vector<std::vector<int>>> f = {
      {4, {{0, 1, 2}, {0, 1, 3}, {0, 2, 3}, {1, 2, 3}}},
      {5, {{0, 1, 2, 3}, {4, 5, 6, 7}, {0, 1, 5, 4}, {1, 2, 6, 5}, {2, 3, 7, 6}, {3, 0, 4, 7}}},
      {6, {{0, 1, 2}, {3, 4, 5}, {0, 1, 4, 3}, {1, 2, 5, 4}, {2, 0, 3, 5}}},
      {7, {{0, 1, 2, 3}, {0, 1, 4}, {1, 2, 4}, {2, 3, 4}, {3, 0, 4}}}};
  return f.at(type);
}

// Are two elements sharing a face on the same side of it (their centroids
// on one side of the plane through its first three corners)?
static bool is_tangled() {
  std::vector<std::size_t> tags;
  std::vector<double> xyz, param;
  gmsh::model::mesh::getNodes(tags, xyz, param);
  std::map<std::size_t, std::array<double, 3>> at;
  for (std::size_t i = 0; i < tags.size(); ++i) at[tags[i]] = {xyz[3 * i], xyz[3 * i + 1], xyz[3 * i + 2]};
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> etags, nodes;
  gmsh::model::mesh::getElements(types, etags, nodes, 3);
  // face (sorted nodes) -> first three corners and the centroid of each side
  std::map<std::vector<std::size_t>, std::vector<std::array<std::array<double, 3>, 4>>> sides;
  for (std::size_t t = 0; t < types.size(); ++t) {
    const std::size_t n = nodes[t].size() / etags[t].size();
    for (std::size_t e = 0; e < etags[t].size(); ++e) {
      const std::size_t* v = nodes[t].data() + e * n;
      std::array<double, 3> c{0, 0, 0};
      for (std::size_t k = 0; k < n; ++k)
        for (int d = 0; d < 3; ++d) c[d] += at[v[k]][d] / n;
      for (const auto& f : faces_of(types[t])) {
        std::vector<std::size_t> key;
        for (int k : f) key.push_back(v[k]);
        std::sort(key.begin(), key.end());
        sides[key].push_back({at[key[0]], at[key[1]], at[key[2]], c});
      }
    }
  }
  for (const auto& [key, s] : sides) {
    if (s.size() != 2) continue;
    const auto &a = s[0][0], &b = s[0][1], &c = s[0][2];
    const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
    const double nrm[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    double side[2];
    for (int i = 0; i < 2; ++i)
      side[i] = (s[i][3][0] - a[0]) * nrm[0] + (s[i][3][1] - a[1]) * nrm[1] + (s[i][3][2] - a[2]) * nrm[2];
    if (side[0] * side[1] > 0) return true;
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
    if (has_duplicate_elements() || is_tangled()) {
      std::fprintf(stderr, "mesh_geo: %s: Gmsh made an invalid mesh\n", argv[1]);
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
