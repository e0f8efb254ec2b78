// Spatial queries of one body surface against mesh cells: walks in a
// bounding-box tree of our own (geometry/distance_tree.hpp), decisions by
// CGAL's exact predicates (filtered, so exact results at double speed).
// CGAL stays behind this interface: no CGAL header leaks into the rest.
#pragma once
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include "geometry/distance_tree.hpp"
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

  // The same answer, for a cell whose possible triangles are known: `among`
  // holds every triangle that can touch it (null: search the tree). Appends
  // to `touching` the triangles that touch the cell's bounding box widened
  // by a rounding margin: the candidates of its children, whose corners are
  // means of its own and so lie in that box. Passes after the first then
  // test a short list instead of walking the tree from its root.
  bool crosses(const Mesh& m, Index c, Criterion crit, const std::span<const std::int32_t>* among,
               std::vector<std::int32_t>& touching) const;
  // Appends the `touching` list of cell c alone (no crossing test), from the
  // tree, sorted: for a cell split without having been queried (the balance).
  void touching(const Mesh& m, Index c, std::vector<std::int32_t>& out) const;
  // Appends, in no set order, every triangle whose bounding box meets cell
  // c's box widened as for `touching`: a superset of that list, without
  // the exact test, for consumers any extra triangle leaves unchanged (the
  // mask's crossing counts, where a triangle off a segment counts 0).
  void near_box(const Mesh& m, Index c, std::vector<std::int32_t>& out) const;
  // The same for the box [lo, hi].
  void near_box(const double lo[3], const double hi[3], std::vector<std::int32_t>& out) const;
  // Can the surface come within `reach` of the box [lo, hi]? From the
  // surface's bounding box alone: false only when it cannot.
  bool may_reach(const double lo[3], const double hi[3], double reach) const;

  // The change of the winding number from a to each x[k] (k < count),
  // counted from the surface's crossings of the segment (+1 where it passes
  // from the side the triangles face to the other), against the triangles
  // `among`, which must hold every triangle the segments can meet (more do
  // no harm). Each triangle's plane and a's side of it are computed once.
  // Exact orientations; ok[k] is false when segment k meets an edge or a
  // corner, or an end lies on a triangle's plane where it meets it: then its
  // count is not trusted.
  void winding_changes(const double a[3], const double* const* x, int count, std::span<const std::int32_t> among,
                       int* change, bool* ok) const;
  // Does p lie on one of the triangles `among` (exactly)? Where every
  // segment to a point fails in winding_changes, this tells a point of the
  // surface itself from a run of bad luck.
  bool on_surface(const double p[3], std::span<const std::int32_t> among) const;
  // The winding number at p, counted the same way along an axis-parallel
  // segment from p to a point beyond the surface's box (where it is 0),
  // trying the six directions nearest exit first; false when every one
  // meets an edge or a corner.
  bool winding_from_outside(const double p[3], int& w) const;

  // Unsigned distance from p to the surface; `cutoff` when it is farther
  // than `cutoff` (a bounded query: only the tree near p is searched).
  double distance(const double p[3], double cutoff) const;
  // Is some point of the surface within distance r of p? Never false when
  // one is; may be true when one is only within r plus a rounding margin
  // (DistanceTree::rounding), so that a test built on it errs on the safe side.
  bool within(const double p[3], double r) const;
  // The tree behind every walk, for callers that need the nearest triangle
  // itself.
  const DistanceTree& distance_tree() const;


  // crosses(m, c, Criterion::Exact) for cells whose possible triangles are
  // listed: the children of one refined cell, which share a list (the
  // mask's cut test in the refinement, refine/pipeline.cpp). The list's
  // triangles and their boxes are read once for all the cells that ask with
  // it; each cell then tests those whose box meets its own, where a walk of
  // the tree from its root costs more.
  class Listed {
  public:
    explicit Listed(const BodyIndex& index) : index_(index) {}
    // Reads `list`, which must hold every triangle that can touch the
    // bounding box of each cell asked after it.
    void load(std::span<const std::int32_t> list);
    bool crosses(const Mesh& m, Index c);

  private:
    const BodyIndex& index_;
    std::vector<std::int32_t> list_;
    std::vector<double> boxes_;  // per triangle: lo[3], hi[3], its 9 coordinates
    std::vector<std::int32_t> cand_;
  };

  std::size_t triangles() const;
  // Triangle id of the surface it was built from, exactly (the tree keeps
  // its vertices): the caller may free its surface and build what else it needs
  // from these (the mask's winding tree).
  std::array<double, 9> triangle(std::int32_t id) const;

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace immerse
