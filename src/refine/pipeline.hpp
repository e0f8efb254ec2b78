// The paper's MeshPreprocessing loop, on flat arrays:
//   passes 1..b_max      flag cells in boxes, balance, split, find interfaces
//   passes b_max+1..     flag cells a body crosses below its level, balance,
//                        split, find interfaces, until nothing is flagged.
// No global state: everything a run needs is in its arguments.
#pragma once
#include <array>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "geometry/body_index.hpp"
#include "geometry/winding_number.hpp"
#include "refine/adjacency.hpp"
#include "refine/interfaces.hpp"
#include "refine/split_tables.hpp"

namespace immerse {

struct BoxRegion {
  std::array<double, 3> lo{}, hi{};
  int level = 0;
};

// A distance band: every cell within `distance` of the surface reaches `level`.
struct Band {
  int level = 0;
  double distance = 0;
};

struct BodyTarget {
  std::string name;
  const BodyIndex* index = nullptr;
  int level = 0;                  // cells the surface crosses reach this level
  std::vector<Band> bands;
  int inside_level = 0;           // cells whose centre is inside reach this level (0: off)
  const WindingNumber* winding = nullptr;  // needed when inside_level > 0
  // Run the mask's cut test of the cells each pass makes at the body's
  // level in that pass (RefineResult::body_cut), where the parent's short
  // list of triangles is at hand, instead of a walk of the tree per cell
  // after: for a body whose index is the mask's (not one refined around
  // several positions, whose index is their union).
  bool cut_for_mask = false;
};

struct RefineOptions {
  std::vector<BoxRegion> boxes;
  bool balance = true;
  Criterion criterion = Criterion::Exact;
  // InPlane for one-layer extruded meshes, prepared by prepare_extruded().
  SplitKind split = SplitKind::Isotropic;
  // Bytes the refined mesh may take (core/memory.hpp estimates); 0: no limit.
  // A pass that would exceed it raises InputError naming `origin`.
  double memory_limit = 0;
  std::string origin;
};

struct PassReport {
  int pass = 0;
  std::string stage;              // "box" or "body"
  Index candidates = 0;           // cells queried
  Index flagged = 0;              // by the box or body test
  Index balanced = 0;             // added by the 2:1 balance
  Index cells = 0;                // after the split
  double t_flag = 0, t_balance = 0, t_split = 0, t_interfaces = 0;  // seconds
};

struct RefineResult {
  Mesh mesh;
  Interfaces interfaces;
  std::vector<PassReport> passes;
  Index unbalanced_faces = 0;     // faces more than one level apart (balance off)
  // Edge midpoints and face centres, by topology key: kept through the
  // passes without the balance; with it empty (the interface rows hold
  // every hanging node: midpoints_of_masters makes the maps from them).
  Midpoints midpoints;
  Adjacency adjacency;            // what lies across each face (empty without balance)
  // Per body target, per cell: 2 where the body crosses the cell (the
  // mask's exact test), 1 where it does not, 0 not decided (cells below the
  // body's level, children of a cell the body did not cross, cells split
  // again after, cells made before these passes); empty for a target
  // without cut_for_mask, or where no body pass split. And per body the
  // seconds those tests took. Both empty when no target has cut_for_mask.
  std::vector<FillLater<std::uint8_t>> body_cut;
  std::vector<double> t_body_cut;
};

// Refuses (InputError naming `origin`) a mesh of more cells than one
// partition holds: 32-bit ids in the interface rows, and with the balance
// 16 x cell ids in the adjacency codes.
void check_partition_cells(double cells, bool balance, const std::string& origin, const std::string& what);

// Called with a stage name and the fraction done, for progress display.
using ProgressFn = std::function<void(const std::string&, double)>;

RefineResult refine(Mesh mesh, std::span<const BodyTarget> bodies, const RefineOptions& opt,
                    const ProgressFn& progress = {});
// The same, for a mesh whose conforming adjacency the caller has already
// (a generated box's, cartesian_adjacency): it is not searched for again.
// Read with the balance only (and then it must have the mesh's size).
RefineResult refine(Mesh mesh, Adjacency adjacency, std::span<const BodyTarget> bodies, const RefineOptions& opt,
                    const ProgressFn& progress = {});

// Goes on refining a result (its mesh, interfaces and, with the balance,
// adjacency; without, midpoints), with the same options: box passes, then
// body passes.
// refine(m, bodies, opt) gives the mesh that refine_more(refine(m, {}, opt),
// bodies, opt) gives: a session that keeps the box-refined background
// re-meshes a moved body from there (bench/micro/remesh.cpp). Passes are
// appended to those of `done`.
RefineResult refine_more(RefineResult done, std::span<const BodyTarget> bodies, const RefineOptions& opt,
                         const ProgressFn& progress = {});

// Interfaces of a mesh as it stands (every unmatched interior face must be a
// master or slave, else InternalError unless allow_open).
Interfaces build_interfaces(const Mesh& m, const Midpoints& mids, bool allow_open,
                            Index* open_count = nullptr);

}  // namespace immerse
