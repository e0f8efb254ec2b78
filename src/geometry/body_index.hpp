// Spatial queries of one body surface against mesh cells, on CGAL's AABB
// tree and exact predicates (filtered, so exact results at double speed).
// CGAL stays behind this interface: no CGAL header leaks into the rest.
#pragma once
#include <memory>

#include "geometry/surface.hpp"
#include "mesh/mesh.hpp"

namespace immerse {

enum class Criterion {
  Exact,  // a triangle intersects the cell's volume
  BBox,   // a triangle intersects the cell's bounding box (the paper's test)
};

class BodyIndex {
public:
  explicit BodyIndex(const Surface& s);
  ~BodyIndex();
  BodyIndex(BodyIndex&&) noexcept;
  BodyIndex& operator=(BodyIndex&&) noexcept;

  // Does the surface cross cell c? Thread-safe (const queries only).
  bool crosses(const Mesh& m, Index c, Criterion crit) const;

  std::size_t triangles() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace immerse
