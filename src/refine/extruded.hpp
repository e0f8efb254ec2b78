// One-layer extruded meshes (the paper's two-dimensional cases): prisms and
// hexahedra extruded along one axis, one cell across the span. They are
// refined in the plane only (split_tables.hpp, kInPlaneSplits).
#pragma once
#include <string>

#include "mesh/mesh.hpp"

namespace immerse {

// The axis (0 x, 1 y, 2 z) along which `m` is one layer of prisms and
// hexahedra, or -1 when there is none or more than one.
int detect_extruded_axis(const Mesh& m);

// Checks that `m` is one layer along `axis` (only prisms and hexahedra, each
// with exactly two faces normal to the axis, both on the boundary), naming
// the first cell that breaks it (InputError on `file`), and reorients every
// cell so that its span faces are hexahedron faces 0 and 5 and prism faces 3
// and 4, as the in-plane split tables expect. Boundary faces follow.
void prepare_extruded(Mesh& m, int axis, const std::string& file);

}  // namespace immerse
