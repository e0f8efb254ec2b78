// Meshes and surfaces the tests build: reference elements of every shape,
// the demo's hybrid mesh, random distortion, analytic bodies.
#pragma once
#include <random>
#include <string>

#include "geometry/surface.hpp"
#include "mesh/mesh.hpp"

namespace immerse::test {

inline std::string source_path(const std::string& rel) { return std::string(IMMERSE_SOURCE_DIR) + "/" + rel; }
inline std::string shared_path(const std::string& rel) { return std::string(IMMERSE_SHARED_DIR) + "/" + rel; }

// One cell of type t on its reference shape (unit corners), boundary faces
// tagged 1 + local face.
Mesh reference_cell(CellType t);

// Moves every node by up to `amount` times the cell size at random, keeping
// nodes on boundary faces fixed, then checks every cell kept a positive
// volume (halving `amount` until it does).
void distort_interior(Mesh& m, double amount, unsigned seed);

// Same, moving every node (boundary too); for single-cell volume tests.
void distort_all(Mesh& m, double amount, unsigned seed);

// The demo's hybrid background (examples/hybrid/hybrid.geo), meshed once.
Mesh hybrid_mesh();

// A triangulated sphere (subdivided icosahedron).
Surface sphere_surface(double cx, double cy, double cz, double r, int subdivisions);

// A torus about the z axis through (cx,cy,cz), radii R (major) and r, as an
// nu x nv grid of quads split into outward triangles.
Surface torus_surface(double cx, double cy, double cz, double R, double r, int nu, int nv);

// A symmetric NACA 00tt airfoil (thickness `t` of the chord), section in the
// x-z plane with its leading edge at the origin, extruded over y in [y0, y1],
// closed and outward. The analytic half-thickness is naca_half_thickness().
Surface naca_surface(double t, double chord, int n, double y0, double y1);
double naca_half_thickness(double t, double chord, double x);

}  // namespace immerse::test
