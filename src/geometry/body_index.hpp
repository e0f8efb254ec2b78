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

  // Unsigned distance from p to the surface; `cutoff` when it is farther
  // than `cutoff` (a bounded query: only the tree near p is searched).
  // Call prepare_distance() once before querying from several threads.
  void prepare_distance();
  double distance(const double p[3], double cutoff) const;
  // Is some point of the surface within distance r of p?
  bool within(const double p[3], double r) const;


  std::size_t triangles() const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace immerse
