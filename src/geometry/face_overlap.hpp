// Finds boundary faces that lie on top of each other: two blocks of a mesh
// meshed separately on a shared surface (their triangulations differ, so no
// face matches and no edge is left open, yet the blocks are not connected).
#pragma once
#include <cstddef>
#include <optional>
#include <utility>
#include <vector>

namespace immerse {

// `faces`: #faces*12 coordinates, 4 points per face (a triangle repeats its
// third point). Returns the indices of a pair of faces that overlap, if any.
std::optional<std::pair<std::size_t, std::size_t>> find_overlapping_faces(
    const std::vector<double>& faces);

}  // namespace immerse
