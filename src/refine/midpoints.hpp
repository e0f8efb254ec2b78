// The nodes created on shared entities, kept across passes so that a
// neighbour refined later finds them: edge midpoints by edge key, quad-face
// centres by face key. Lookup is purely topological.
#pragma once
#include "mesh/key_map.hpp"

namespace immerse {

struct Midpoints {
  KeyMap edge;  // edge_key(a,b) -> midpoint node
  KeyMap quad;  // quad_key(corners) -> centre node
};

}  // namespace immerse
