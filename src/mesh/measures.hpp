// Geometric measures of cells and faces. Quadrilateral faces are bilinear
// patches: their area vector and the volume they bound are integrated
// exactly (the mean of the two diagonal triangulations is exact for a
// bilinear patch), so a hexahedron's volume is its exact trilinear volume and
// the children of a split sum to their parent to round-off, distorted or not.
#pragma once
#include <array>

#include "mesh/mesh.hpp"

namespace immerse {

using Vec3 = std::array<double, 3>;

// Mean of the corner nodes (the paper's and the box test's "centroid").
Vec3 cell_centroid(const Mesh& m, Index c);

// Signed volume; positive for a correctly oriented cell.
double cell_volume(const Mesh& m, Index c);

// Exact area vector (integral of n dA, outward from the owner) of a face
// given by 3 or 4 points.
Vec3 face_area_vector(const Mesh& m, const Index* nodes, int n);

// Axis-aligned bounding box of a cell: lo[3], hi[3].
void cell_bbox(const Mesh& m, Index c, double lo[3], double hi[3]);

// Length scale of a cell: cube root of its volume.
double cell_size(const Mesh& m, Index c);

}  // namespace immerse
