// The solver's immersed geometry on the refined mesh: for every cell centre
// and every node, whether it lies inside a body and which (the paper's mask
// function chi), and the signed distance to the nearest body surface.
//
// The winding number is exact but costs a tree walk per query, so it is
// evaluated only where the answer can change: at the cells the surface
// crosses (and their nodes), and at one seed per connected region of uncut
// cells; every other cell and node takes its region's label. Two
// face-neighbours that the surface crosses neither of see the same side,
// because the segment between their centroids stays inside the two cells.
// A region whose label disagrees with the exact labels of the cut cells'
// nodes it touches leaks through a hole in the surface: its cells and nodes
// are then evaluated one by one. With one closed body even those queries
// mostly go: the seeds and the cut cells' points are labelled by counting
// exact crossings (mask.cpp), along detours where a segment meets an edge
// or a corner of the surface; a point on that surface is inside (the closed
// body), and the winding number decides only what no detour settles.
#pragma once
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/default_init.hpp"
#include "geometry/body_index.hpp"
#include "geometry/winding_number.hpp"
#include "refine/adjacency.hpp"
#include "refine/interfaces.hpp"

namespace immerse {

struct BodyQueries {
  const BodyIndex* index = nullptr;
  // The winding numbers: a tree built by the caller, or else one the mask
  // builds when it first needs one (with one closed body the crossings
  // label most points, and often every one), from `surface` or, without
  // it, from the index's copy of the triangles (the same surface).
  const WindingNumber* winding = nullptr;
  bool closed = false;  // is_closed(surface): lets the mask skip queries (mask.cpp)
  const Surface* surface = nullptr;
  // Per cell, the cut test the refinement ran with this index
  // (RefineResult::body_cut: 2 crossed, 1 not, 0 not run), or empty: the
  // mask tests only the cells it did not decide.
  std::span<const std::uint8_t> cut;
};

struct MaskOptions {
  bool distance = true;
  double cutoff = INFINITY;  // distances beyond are reported as +-cutoff
  bool solid_fraction = false;
  // Cells below this level are known to be uncut and are not tested: the
  // refinement split every cell a body crossed below the body's level, so
  // after it no cell below the lowest body level is cut (0: test every cell).
  int uncut_below = 0;
  // The cut cells whose crossings are counted at a time (48 bytes each are
  // kept until they are taken). The labels the crossings decide do not
  // depend on it (exact winding numbers); which points are left to a
  // winding query, whose answer is not exact so near the surface, may. The
  // tests make it small.
  std::size_t crossing_block = std::size_t(1) << 16;
  // Seconds the refinement spent on the cut tests it hands over
  // (BodyQueries::cut): counted in Mask::t_cut.
  double t_cut_before = 0;
};

struct Mask {
  // Pooled: large, and made after the refinement frees its maps, whose pages
  // they take over (core/big_blocks.hpp).
  Pooled<std::uint8_t> cell_inside, node_inside;  // 1 inside some body
  Pooled<std::int32_t> cell_body, node_body;           // first body containing it, -1 none
  Pooled<double> cell_distance, node_distance;         // signed, negative inside; empty if off
  // Fraction of each cell's volume inside a body (empty if off): 0 or 1 for
  // uncut cells; for cut cells the volume-weighted share of sample points
  // inside, 5 per tetrahedron of the cell's fan decomposition.
  Pooled<double> solid_fraction;
  Index cut_cells = 0, regions = 0, winding_queries = 0, fraction_queries = 0;
  Index leaky_cells = 0;  // cells of regions that leak through a hole, evaluated one by one
  Index crossing_points = 0;  // seeds and cut cells' points labelled by counting crossings (one closed body)
  double t_cut = 0, t_label = 0, t_distance = 0, t_fraction = 0;  // seconds
};

// Bodies that overlap: a point is labelled with the first body (in order)
// that contains it; its distance is to the nearest of all surfaces.
// `adj`, when the refinement kept one, gives the conforming neighbours
// without a face search.
Mask compute_mask(const Mesh& m, const Interfaces& ifs, std::span<const BodyQueries> bodies,
                  const MaskOptions& opt, const Adjacency* adj = nullptr);
// The same, taking the adjacency over: it is freed once the regions are
// joined (its last read), so that the labels' arrays reuse its pages, the
// mask's peak (88 MB of the level-6 case's 3.9 M cells). For a caller that
// needs it no more.
Mask compute_mask(const Mesh& m, const Interfaces& ifs, std::span<const BodyQueries> bodies,
                  const MaskOptions& opt, Adjacency&& adj);

}  // namespace immerse
