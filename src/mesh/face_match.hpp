// Topological face matching: pairs every cell face with the face of the
// neighbouring cell that has the same corner ids. Works by sorting
// (hash of sorted corners, cell*8+face) records, so it is one flat pass plus
// a parallel sort, and never compares coordinates.
#pragma once
#include <vector>

#include "mesh/mesh.hpp"

namespace immerse {

// A cell face packed as cell*8 + local face.
using CellFace = Index;
inline CellFace pack_cf(Index c, int f) { return c * 8 + f; }
inline Index cf_cell(CellFace cf) { return cf >> 3; }
inline int cf_face(CellFace cf) { return int(cf & 7); }

struct FaceMatch {
  std::vector<CellFace> unmatched;            // faces seen once, sorted
  std::vector<std::pair<CellFace, CellFace>> pairs;  // conforming faces (a < b)
  std::vector<CellFace> overused;             // faces with more than two cells
};

// `keep_pairs` = false saves the memory of the pair list when only the
// unmatched faces are wanted.
FaceMatch match_faces(const Mesh& m, bool keep_pairs);

}  // namespace immerse
