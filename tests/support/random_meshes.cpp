#include "support/random_meshes.hpp"

#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "io/mesh_input.hpp"
#include "mesh/measures.hpp"
#include "support/analytic_bodies.hpp"
#include "support/fixtures.hpp"

extern char** environ;

namespace immerse::test {
namespace {

void run_mesh_geo(const std::string& geo, const std::string& msh) {
  const std::string tool = IMMERSE_MESH_GEO;
  char* argv[] = {const_cast<char*>(tool.c_str()), const_cast<char*>(geo.c_str()), const_cast<char*>(msh.c_str()), nullptr};
  pid_t pid;
  if (posix_spawn(&pid, tool.c_str(), nullptr, nullptr, argv, environ) != 0)
    throw std::runtime_error("cannot start " + tool);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("Gmsh failed on " + geo + " (status " + std::to_string(status) + ")");
}

double det3(const double a[3], const double b[3], const double c[3]) {
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}

// Jacobian determinant of cell c's map at reference point (u, v, w):
// trilinear for the hexahedron, linear in the triangle times linear in w for
// the prism (CGNS corner order).
double jacobian(const Mesh& m, Index c, double u, double v, double w) {
  auto cn = m.cell_nodes(c);
  double d[3][3] = {};  // d[k] = dx/d(u, v, w)[k]
  auto add = [&](int corner, double du, double dv, double dw) {
    const double* p = m.point(cn[corner]);
    for (int i = 0; i < 3; ++i) d[0][i] += du * p[i], d[1][i] += dv * p[i], d[2][i] += dw * p[i];
  };
  if (m.type[c] == CellType::Hex) {
    static const int ref[8][3] = {{0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}};
    for (int k = 0; k < 8; ++k) {
      const double a = ref[k][0] ? u : 1 - u, b = ref[k][1] ? v : 1 - v, g = ref[k][2] ? w : 1 - w;
      const double sa = ref[k][0] ? 1 : -1, sb = ref[k][1] ? 1 : -1, sg = ref[k][2] ? 1 : -1;
      add(k, sa * b * g, a * sb * g, a * b * sg);
    }
  } else {  // prism: L0 = 1 - u - v, L1 = u, L2 = v
    const double L[3] = {1 - u - v, u, v}, Lu[3] = {-1, 1, 0}, Lv[3] = {-1, 0, 1};
    for (int k = 0; k < 3; ++k) {
      add(k, Lu[k] * (1 - w), Lv[k] * (1 - w), -L[k]);
      add(k + 3, Lu[k] * w, Lv[k] * w, L[k]);
    }
  }
  return det3(d[0], d[1], d[2]);
}

}  // namespace

bool jacobians_positive(const Mesh& m) {
  const int n = 8;  // children to three levels
  for (Index c = 0; c < m.num_cells(); ++c) {
    auto cn = m.cell_nodes(c);
    switch (m.type[c]) {
      case CellType::Tet:
        if (!(cell_volume(m, c) > 0)) return false;
        break;
      case CellType::Pyramid:
        // Each base corner with its two base neighbours and the apex.
        for (int k = 0; k < 4; ++k) {
          const double* o = m.point(cn[k]);
          double e[3][3];
          const Index to[3] = {cn[(k + 1) % 4], cn[(k + 3) % 4], cn[4]};
          for (int j = 0; j < 3; ++j)
            for (int i = 0; i < 3; ++i) e[j][i] = m.point(to[j])[i] - o[i];
          if (!(det3(e[0], e[1], e[2]) > 0)) return false;
        }
        break;
      case CellType::Prism:
        for (int i = 0; i <= n; ++i)
          for (int j = 0; i + j <= n; ++j)
            for (int k = 0; k <= n; ++k)
              if (!(jacobian(m, c, double(i) / n, double(j) / n, double(k) / n) > 0)) return false;
        break;
      case CellType::Hex:
        for (int i = 0; i <= n; ++i)
          for (int j = 0; j <= n; ++j)
            for (int k = 0; k <= n; ++k)
              if (!(jacobian(m, c, double(i) / n, double(j) / n, double(k) / n) > 0)) return false;
        break;
    }
  }
  return true;
}

void distort_keeping_jacobians(Mesh& m, double amount, unsigned seed) {
  for (double a = amount; a > 1e-3; a /= 2) {
    Mesh d = m;
    distort_interior(d, a, seed);
    if (jacobians_positive(d)) {
      m = std::move(d);
      return;
    }
  }
}

std::string hybrid_geo(const MeshSpec& s) {
  // Block k spans [xs[k], xs[k+1]]; its type is kind[k]: 0 prisms, 1 hexahedra, 2 tetrahedra.
  static const int perms[6][3] = {{0, 1, 2}, {0, 2, 1}, {1, 0, 2}, {1, 2, 0}, {2, 0, 1}, {2, 1, 0}};
  const int* kind = perms[s.order % 6];
  const double xs[4] = {0, s.cuts[0], s.cuts[1], s.size[0]};
  std::ostringstream g;
  g.precision(17);
  g << "General.NumThreads = 1;\nMesh.RandomSeed = " << s.seed << ";\nMesh.Algorithm = " << s.algorithm
    << ";\nMesh.Algorithm3D = 1;\n"  // Delaunay: the only 3D algorithm that makes pyramids on quads
    << "Mesh.MshFileVersion = " << (s.version == 22 ? "2.2" : "4.1") << ";\nMesh.Binary = " << s.binary << ";\n";
  for (int i = 0; i < 4; ++i)
    g << "Point(" << i + 1 << ") = {" << xs[i] << ", 0, 0, " << s.h << "}; Point(" << i + 5 << ") = {" << xs[i] << ", "
      << s.size[1] << ", 0, " << s.h << "};\n";
  g << "Line(1) = {1, 2}; Line(2) = {2, 3}; Line(3) = {3, 4};\n"
       "Line(4) = {5, 6}; Line(5) = {6, 7}; Line(6) = {7, 8};\n"
       "Line(7) = {1, 5}; Line(8) = {2, 6}; Line(9) = {3, 7}; Line(10) = {4, 8};\n";
  for (int k = 0; k < 3; ++k)
    g << "Curve Loop(" << k + 1 << ") = {" << k + 1 << ", " << k + 8 << ", -" << k + 4 << ", -" << k + 7
      << "}; Plane Surface(" << k + 1 << ") = {" << k + 1 << "};\n";
  g << "Transfinite Curve{7, 8, 9, 10} = " << s.ny + 1 << ";\n";
  for (int k = 0; k < 3; ++k)
    if (kind[k] == 1)
      g << "Transfinite Curve{" << k + 1 << ", " << k + 4 << "} = " << s.nx + 1 << "; Transfinite Surface{" << k + 1
        << "}; Recombine Surface{" << k + 1 << "};\n";
  // Layered blocks first, so that the surfaces they share with the
  // tetrahedra are their quads.
  for (int pass = 0; pass < 2; ++pass)
    for (int k = 0; k < 3; ++k) {
      if ((kind[k] == 2) != (pass == 1)) continue;
      g << "e" << k << "[] = Extrude {0, 0, " << s.size[2] << "} { Surface{" << k + 1 << "}; ";
      if (kind[k] != 2) g << "Layers{" << s.nz << "}; Recombine; ";
      g << "};\n";
    }
  // Extrude returns [0] top, [1] volume, [2..5] the sides in curve-loop order.
  g << "Physical Surface(\"xmin\", 1) = {e0[5]};\n"
       "Physical Surface(\"xmax\", 2) = {e2[3]};\n"
       "Physical Surface(\"ymin\", 3) = {e0[2], e1[2], e2[2]};\n"
       "Physical Surface(\"ymax\", 4) = {e0[4], e1[4], e2[4]};\n"
       "Physical Surface(\"zmin\", 5) = {1, 2, 3};\n"
       "Physical Surface(\"zmax\", 6) = {e0[0], e1[0], e2[0]};\n"
       "Physical Volume(\"fluid\", 10) = {e0[1], e1[1], e2[1]};\n";
  return g.str();
}

Mesh make_hybrid_mesh(const MeshSpec& s, const std::string& dir) {
  const std::string geo = dir + "/background.geo", msh = dir + "/background.msh";
  // Gmsh 4.8 now and then fails, or makes duplicate tetrahedra or a flat
  // pyramid (which immerse's reader rejects), on a valid geometry, whatever
  // the seed; a slightly larger point size works.
  Mesh m;
  for (int attempt = 0;; ++attempt) {
    MeshSpec t = s;
    t.h *= 1 + 0.05 * attempt;
    std::ofstream(geo) << hybrid_geo(t);
    try {
      run_mesh_geo(geo, msh);
      m = read_gmsh(msh);
      break;
    } catch (const std::runtime_error&) {
      if (attempt == 4) throw;
    }
  }
  if (s.rotation != std::array<double, 4>{1, 0, 0, 0}) {
    const auto R = rotation_matrix(s.rotation);
    const double c[3] = {s.size[0] / 2, s.size[1] / 2, s.size[2] / 2};
    for (Index n = 0; n < m.num_nodes(); ++n) {
      double* p = m.xyz.data() + 3 * n;
      const double q[3] = {p[0] - c[0], p[1] - c[1], p[2] - c[2]};
      for (int d = 0; d < 3; ++d) p[d] = c[d] + R[3 * d] * q[0] + R[3 * d + 1] * q[1] + R[3 * d + 2] * q[2];
    }
  }
  return m;
}

TempDir::TempDir() {
  std::string t = (std::filesystem::temp_directory_path() / "immerse-random-XXXXXX").string();
  if (!mkdtemp(t.data())) throw std::runtime_error("cannot create a temporary directory");
  path = t;
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path, ec);
}

}  // namespace immerse::test
