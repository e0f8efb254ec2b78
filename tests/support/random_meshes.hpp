// Random hybrid backgrounds from Gmsh: a box of three blocks along x
// (prisms, hexahedra, tetrahedra with pyramids where they meet quads) in a
// random order, with random sizes, mesh seed, 2D algorithm and file format,
// optionally rotated. Meshed in a child process (the `mesh_geo` tool): the
// Gmsh 4.8 SDK aborts when a geometry is meshed twice in one process.
#pragma once
#include <array>
#include <string>

#include "mesh/mesh.hpp"

namespace immerse::test {

struct MeshSpec {
  std::array<double, 3> size{3, 1, 1};
  std::array<double, 2> cuts{1, 2};   // x of the block boundaries
  int order = 0;                      // permutation of (prisms, hexahedra, tetrahedra), 0..5
  double h = 0.3;                     // Gmsh point size (the unstructured blocks)
  int nx = 4, ny = 4, nz = 3;         // hexahedra along x, cells along y (lines), layers along z
  int algorithm = 6;                  // Gmsh Mesh.Algorithm (2D): 1, 2, 5 or 6 (9 makes flat cells)
  int seed = 1;                       // Mesh.RandomSeed
  int version = 41;                   // MSH 22 or 41
  int binary = 0;
  std::array<double, 4> rotation{1, 0, 0, 0};  // about the box centre, quaternion
};

// The .geo text for `s` (unrotated; patches xmin xmax ymin ymax zmin zmax =
// tags 1..6).
std::string hybrid_geo(const MeshSpec& s);

// Meshes `s` in a child process in `dir`, reads the .msh with immerse's
// reader and applies the rotation. When Gmsh fails, tries a point size 5%,
// 10%, ... 20% larger; then throws std::runtime_error.
Mesh make_hybrid_mesh(const MeshSpec& s, const std::string& dir);

// Does every cell's map from its reference shape keep a positive Jacobian
// at the corners of its children to three levels (hexahedra and prisms: on
// a grid of 9 points per direction; pyramids at the corners; tetrahedra: the
// volume)? A cell with a positive volume but a negative Jacobian somewhere
// splits into inverted children.
bool jacobians_positive(const Mesh& m);

// distort_interior, halving `amount` until jacobians_positive() holds (no
// distortion if it never does).
void distort_keeping_jacobians(Mesh& m, double amount, unsigned seed);

// A fresh temporary directory, removed with its contents by the destructor.
struct TempDir {
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string path;
};

}  // namespace immerse::test
