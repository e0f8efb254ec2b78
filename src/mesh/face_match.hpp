// Topological face matching: pairs every cell face with the face of the
// neighbouring cell that has the same corner ids. One flat pass builds
// (face key, cell*8+face) records, a parallel sort groups them; coordinates
// are never compared.
#pragma once
#include <utility>
#include <vector>

#include "mesh/face_key.hpp"
#include "mesh/mesh.hpp"

namespace immerse {

// A cell face packed as cell*8 + local face.
using CellFace = Index;
inline CellFace pack_cf(Index c, int f) { return c * 8 + f; }
inline Index cf_cell(CellFace cf) { return cf >> 3; }
inline int cf_face(CellFace cf) { return int(cf & 7); }

// A cell face with its key, ordered by key, then by cell face: sorted, the
// faces of one key come together in an order fixed by the mesh alone.
struct KeyedFace {
  FaceKey key;
  CellFace cf;
  bool operator<(const KeyedFace& o) const { return key != o.key ? key < o.key : cf < o.cf; }
};

struct FaceMatch {
  // Faces seen once, sorted by key (unmatched_key[i] is unmatched[i]'s key),
  // so that a face can be looked up by its corners with a binary search.
  std::vector<FaceKey> unmatched_key;
  std::vector<CellFace> unmatched;
  // Positions in `unmatched`, in cell order: for passes that read the cells'
  // arrays, which would otherwise be visited at random.
  std::vector<Index> by_cell;
  std::vector<std::pair<CellFace, CellFace>> pairs;  // conforming faces, if kept
  std::vector<CellFace> overused;                    // faces of more than two cells

  // Position of the unmatched face with these corners, or -1.
  Index find_unmatched(const Index* nodes, int n) const;
};

// `keep_pairs` = false saves the memory of the pair list when only the
// unmatched faces are wanted.
FaceMatch match_faces(const Mesh& m, bool keep_pairs);

}  // namespace immerse
