// Reading the background mesh: a Gmsh file through the Gmsh SDK, or the
// built-in Cartesian box. Both return a level-0 Mesh whose `root` holds the
// input cell's id (the Gmsh element tag, or the index in the box), checked
// by check_input_mesh() for what the refinement relies on.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "mesh/mesh.hpp"

namespace immerse {

struct Adjacency;  // refine/adjacency.hpp

// .msh (2.2 or 4.1, ASCII or binary) or .geo (meshed in 3D on the fly).
Mesh read_gmsh(const std::string& path);

struct CartesianSpec {
  std::array<double, 3> lo{}, hi{};
  std::array<Index, 3> cells{};
};
// Hexahedra on a regular grid, with patches xmin xmax ymin ymax zmin zmax
// (tags 1..6).
Mesh make_cartesian(const CartesianSpec& spec);
// What lies across each face of make_cartesian(spec)'s cells, from the grid
// itself: conforming_adjacency() of that mesh without its search of the
// faces (0.035-0.037 s for the suite's 204,800 cells in a loop, more in a
// command, whose memory is fresh).
Adjacency cartesian_adjacency(const CartesianSpec& spec);

// Boundary elements as read, before they are attached to their owner cell.
struct RawBoundary {
  std::vector<Index> nodes;       // #faces*4, triangles padded with -1
  std::vector<std::int32_t> tag;  // #faces, physical tag
  std::vector<Index> id;          // #faces, element tag in the file
};

// Checks a level-0 mesh and attaches the boundary elements to their owner
// (cell, local face). Rejects, naming `file` and the element: inverted cells,
// faces shared by more than two cells, a non-conforming mesh, and boundary
// elements that are not a boundary face of a volume element. Boundary faces
// that carry no physical group go to a patch "unassigned" (tag 0).
void check_input_mesh(Mesh& m, const RawBoundary& raw, const std::string& file);

}  // namespace immerse
