// immerse: refine a hybrid mesh around immersed bodies.
//   immerse refine [case.toml] [flags]   refine and write
//   immerse info OUT.h5                  summary of a written mesh
// Exit codes: 0 success, 1 bad input, 2 bad command line, 3 output failed,
// 4 internal error (a bug: please report with the input).
#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_group.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <climits>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <future>
#include <map>
#include <memory>
#include <set>
#include <stdexcept>
#include <thread>

#include "app/config.hpp"
#include "app/malloc_tuning.hpp"
#include "app/report.hpp"
#include "core/error.hpp"
#include "core/memory.hpp"
#include "geometry/closed_surface.hpp"
#include "geometry/mask.hpp"
#include "geometry/placement.hpp"
#include "refine/extruded.hpp"
#include "geometry/surface.hpp"
#include "io/native_h5.hpp"

#ifndef IMMERSE_VERSION
#define IMMERSE_VERSION "0.0.0"
#endif

namespace immerse {
namespace {

enum Exit { kOk = 0, kInput = 1, kUsage = 2, kOutput = 3, kInternal = 4 };

std::vector<double> parse_list(const std::string& s, std::size_t n, const std::string& flag) {
  std::vector<double> v;
  std::size_t pos = 0;
  while (pos <= s.size()) {
    const std::size_t end = std::min(s.find(',', pos), s.size());
    const std::string item = s.substr(pos, end - pos);
    char* stop = nullptr;
    const double x = std::strtod(item.c_str(), &stop);
    if (item.empty() || *stop != '\0' || !std::isfinite(x))
      throw InputError("", flag + " " + s + ": '" + item + "' is not a number");
    v.push_back(x);
    pos = end + 1;
  }
  if (v.size() != n)
    throw InputError("", flag + " " + s + ": expected " + std::to_string(n) + " comma-separated numbers");
  return v;
}

struct Flags {
  std::string config, mesh, cartesian, cells, criterion, format, extruded;
  std::vector<std::string> stl, box, outputs;
  std::vector<std::string> rotate, translate, scale;  // "K:values", K = index of the --stl before
  std::vector<int> level, box_level;
  bool no_balance = false, quiet = false, no_mask = false, no_distance = false, solid_fraction = false, no_sync = false;
  double distance_cutoff = 0;
  double memory_limit = 0;
  int threads = 0;
};

// Applies the flags over the file's configuration: flags win.
Config merge(Config c, const Flags& f) {
  if (!f.mesh.empty() && !f.cartesian.empty())
    throw InputError("", "give either --mesh or --cartesian, not both");
  if (!f.mesh.empty()) {
    c.mesh = f.mesh;
    c.cartesian.reset();
  }
  if (!f.cartesian.empty() || !f.cells.empty()) {
    if (f.cartesian.empty() || f.cells.empty())
      throw InputError("", "--cartesian and --cells go together");
    const auto b = parse_list(f.cartesian, 6, "--cartesian");
    const auto n = parse_list(f.cells, 3, "--cells");
    CartesianSpec s;
    for (int d = 0; d < 3; ++d) {
      s.lo[d] = b[d];
      s.hi[d] = b[3 + d];
      if (n[d] != std::floor(n[d]) || n[d] < 1) throw InputError("", "--cells must be positive integers");
      s.cells[d] = Index(n[d]);
    }
    c.cartesian = s;
    c.mesh.clear();
  }
  if (!f.stl.empty()) {
    if (f.level.size() != f.stl.size())
      throw InputError("", "each --stl needs its own --level (" + std::to_string(f.stl.size()) +
                               " --stl, " + std::to_string(f.level.size()) + " --level)");
    c.bodies.clear();
    for (std::size_t i = 0; i < f.stl.size(); ++i)
      c.bodies.push_back({std::filesystem::path(f.stl[i]).stem().string(), f.stl[i], f.level[i], {}, {}, 0});
    // Placements from --scale/--rotate/--translate, for the --stl before them.
    auto apply = [&](const std::vector<std::string>& vals, const char* flag, std::size_t n, auto&& set) {
      for (const std::string& v : vals) {
        // join_negative_values() prefixed the index of the --stl before it.
        const auto colon = v.find(':');
        IMMERSE_VERIFY(colon != std::string::npos, "placement flag without its body index");
        const std::size_t k = std::stoul(v.substr(0, colon));
        IMMERSE_VERIFY(k < c.bodies.size(), "placement flag for a body that does not exist");
        const auto x = parse_list(v.substr(colon + 1), n, flag);
        auto& ps = c.bodies.at(k).placements;
        if (ps.empty()) ps.emplace_back();
        set(ps[0], x);
      }
    };
    apply(f.scale, "--scale", 1, [](Placement& p, const std::vector<double>& x) {
      if (!(x[0] > 0)) throw InputError("", "--scale must be positive");
      p.scale = x[0];
    });
    apply(f.rotate, "--rotate", 7, [](Placement& p, const std::vector<double>& x) {
      p.axis = {x[0], x[1], x[2]};
      if (p.axis == std::array<double, 3>{0, 0, 0}) throw InputError("", "--rotate: the axis is zero");
      p.point = {x[3], x[4], x[5]};
      p.angle = x[6];
    });
    apply(f.translate, "--translate", 3, [](Placement& p, const std::vector<double>& x) {
      p.translate = {x[0], x[1], x[2]};
    });
  } else if (!f.rotate.empty() || !f.translate.empty() || !f.scale.empty()) {
    throw InputError("", "--rotate, --translate and --scale place the --stl given before them");
  } else if (!f.level.empty()) {
    if (f.level.size() != c.bodies.size())
      throw InputError("", "--level without --stl must give one level per configured body");
    for (std::size_t i = 0; i < f.level.size(); ++i) c.bodies[i].level = f.level[i];
  }
  if (!f.box.empty()) {
    if (f.box_level.size() != f.box.size())
      throw InputError("", "each --box needs its own --box-level");
    c.boxes.clear();
    for (std::size_t i = 0; i < f.box.size(); ++i) {
      const auto b = parse_list(f.box[i], 6, "--box");
      BoxRegion r;
      for (int d = 0; d < 3; ++d) {
        r.lo[d] = b[d];
        r.hi[d] = b[3 + d];
      }
      r.level = f.box_level[i];
      c.boxes.push_back(r);
    }
  } else if (!f.box_level.empty()) {
    throw InputError("", "--box-level needs --box");
  }
  if (!f.criterion.empty()) {
    if (!parse_criterion(f.criterion, c.criterion)) throw InputError("", "--criterion must be exact or bbox");
  }
  if (f.no_balance) c.balance = false;
  if (f.memory_limit > 0) c.memory_limit = f.memory_limit;  // CLI11 rejects <= 0
  if (!f.extruded.empty()) {
    if (!valid_extruded(f.extruded)) throw InputError("", "--extruded must be auto, none, x, y or z");
    c.extruded = f.extruded;
  }
  if (f.no_mask) c.mask = false;
  if (f.no_distance) c.distance = false;
  if (f.solid_fraction) c.solid_fraction = true;
  if (f.no_sync) c.sync = false;
  if (f.distance_cutoff > 0) c.distance_cutoff = f.distance_cutoff;  // CLI11 rejects <= 0
  if (!f.outputs.empty()) c.outputs = f.outputs;
  if (!f.format.empty()) {
    parse_format(f.format);
    c.format = f.format;
  }
  return c;
}

// The native file written on a thread of its own while the mask is
// computed: the mesh's datasets, most of the file, need no mask, and
// writing them is mostly waiting on the disk, which the mask's passes fill.
// The thread asks for the mask once those are out (write_native_h5's
// deferred form). If the mask fails, the thread is told so and leaves no
// file; the mask's own error is what the command reports.
class WriteBesideMask {
 public:
  using clock = std::chrono::steady_clock;
  void start(const std::string& path, const RefineResult& res, const NativeMeta& meta) {
    thread_ = std::thread([this, path, &res, &meta] {
      t0_ = clock::now();
      try {
        write_native_h5(path, res.mesh, res.interfaces, meta, [this] {
          asked_ = clock::now();
          const Mask* m = future_.get();
          got_ = clock::now();
          return m;
        });
      } catch (...) {
        error_ = std::current_exception();
      }
      end_ = clock::now();
    });
  }
  bool started() const { return thread_.joinable(); }
  void ready(const Mask* m) {
    promise_.set_value(m);
    told_ = true;
  }
  // Waits for the file; rethrows the writer's error. Returns the writer's
  // own seconds, its wait for the mask left out.
  double finish() {
    thread_.join();
    if (error_) std::rethrow_exception(error_);
    const auto s = [](clock::time_point a, clock::time_point b) { return std::chrono::duration<double>(b - a).count(); };
    return s(t0_, asked_) + s(got_, end_);
  }
  ~WriteBesideMask() {
    if (!thread_.joinable()) return;
    if (!told_) promise_.set_exception(std::make_exception_ptr(std::runtime_error("the mask was not computed")));
    thread_.join();
  }

 private:
  std::promise<const Mask*> promise_;
  std::shared_future<const Mask*> future_ = promise_.get_future().share();
  std::thread thread_;
  std::exception_ptr error_;
  bool told_ = false;
  clock::time_point t0_, asked_, got_, end_;
};

int run_refine(const Flags& f) {
  using clock = std::chrono::steady_clock;
  std::vector<StageTime> stages;
  auto timed = [&](const char* name, auto&& fn) {
    const auto t0 = clock::now();
    fn();
    stages.push_back({name, std::chrono::duration<double>(clock::now() - t0).count()});
  };

  Config cfg = f.config.empty() ? Config{} : load_config(f.config);
  cfg = merge(std::move(cfg), f);
  validate(cfg, f.config);

  std::unique_ptr<tbb::global_control> threads;
  if (f.threads > 0)
    threads = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism,
                                                    std::size_t(f.threads));
  Progress progress(f.quiet);
  std::vector<std::string> notes;

  // The memory guard, for the background and for every refinement pass.
  const double memory_limit = cfg.memory_limit > 0 ? cfg.memory_limit * 1024.0 * 1024.0 * 1024.0 : available_memory();
  if (cfg.cartesian) {
    const double cells = double(cfg.cartesian->cells[0]) * double(cfg.cartesian->cells[1]) * double(cfg.cartesian->cells[2]);
    check_memory(cells, memory_limit, f.config, "the Cartesian background");
    check_partition_cells(cells, cfg.balance, f.config, "the Cartesian background");
  }

  Mesh mesh;
  timed("read background", [&] {
    if (!f.quiet && !cfg.mesh.empty()) std::printf("reading %s\n", cfg.mesh.c_str());
    mesh = cfg.cartesian ? make_cartesian(*cfg.cartesian) : read_gmsh(cfg.mesh);
    // The SDK's model of the file, freed by its session, stays resident in
    // the heap otherwise: 65 MB of the hybrid case's 84 under the peak.
    if (!cfg.cartesian) return_free_heap();
  });
  const Index cells_in = mesh.num_cells();
  // One-layer extruded meshes are refined in the plane only.
  RefineOptions opt;
  {
    const std::string src = cfg.mesh.empty() ? std::string("cartesian background") : cfg.mesh;
    int axis = -1;
    if (cfg.extruded == "auto") axis = detect_extruded_axis(mesh);
    else if (cfg.extruded != "none") axis = cfg.extruded[0] - 'x';
    if (axis >= 0) {
      prepare_extruded(mesh, axis, src);
      opt.split = SplitKind::InPlane;
      notes.push_back(std::string("one layer extruded along ") + char('x' + axis) +
                      ": refined in the plane only (extruded = \"none\" refines in 3D)");
    }
  }

  // Per body: the surface at its (first) placement, for the mask and the
  // distance, and the union of all its placements, for the refinement.
  std::vector<Surface> surfaces, swept;
  std::vector<BodyIndex> indexes, swept_indexes;
  std::vector<WindingNumber> swept_winding;
  timed("read bodies", [&] {
    for (const BodyConfig& b : cfg.bodies) {
      Surface raw = read_stl(b.file);
      notes.push_back("body " + b.name + ": " + std::to_string(raw.size()) + " triangles (" +
                      (raw.binary ? "binary" : "ASCII") + " STL), " + std::to_string(raw.degenerate) +
                      " degenerate skipped, level " + std::to_string(b.level) +
                      (b.placements.size() > 1 ? ", refined around " + std::to_string(b.placements.size()) + " positions" : ""));
      swept.push_back(b.placements.size() > 1 ? place_all(raw, b.placements) : Surface{});
      surfaces.push_back(b.placements.empty() ? std::move(raw) : place(std::move(raw), b.placements[0]));
    }
  });
  // The mask's closedness tests depend on the surfaces alone: done with the
  // indexing, while the heap is small. (Run beside the refinement they saved
  // about 0.03 s on the re-mesh and added 33 MiB to its peak: their sort
  // buffers, freed in another thread's arena, stayed resident.)
  std::vector<std::uint8_t> closed(surfaces.size(), 0);
  timed("index bodies", [&] {
    // Side by side: the trees' builds have serial stretches (their top
    // levels, the quads) that the closedness tests fill.
    tbb::parallel_invoke(
        [&] {
          if (cfg.mask)
            tbb::parallel_for(std::size_t(0), surfaces.size(), [&](std::size_t i) { closed[i] = is_closed(surfaces[i]); });
        },
        [&] {
          for (std::size_t i = 0; i < surfaces.size(); ++i) {
            indexes.emplace_back(surfaces[i]);
            if (swept[i].size()) swept_indexes.emplace_back(swept[i]);
          }
        });
  });
  std::vector<BodyTarget> targets;
  swept_winding.reserve(surfaces.size());
  // A body's winding tree at its (only) position, when the inside level
  // built one: the mask takes it too.
  std::vector<const WindingNumber*> placed_winding(surfaces.size(), nullptr);
  for (std::size_t i = 0, k = 0; i < cfg.bodies.size(); ++i) {
    const BodyConfig& b = cfg.bodies[i];
    BodyIndex* idx = swept[i].size() ? &swept_indexes[k++] : &indexes[i];
    const WindingNumber* w = nullptr;
    if (b.inside_level > 0) w = &swept_winding.emplace_back(swept[i].size() ? swept[i] : surfaces[i]);
    if (w && !swept[i].size()) placed_winding[i] = w;
    // The refinement runs the mask's cut tests of a body at its one
    // position (the mask's index), not of a union of several.
    targets.push_back({b.name, idx, b.level, b.bands, b.inside_level, w, cfg.mask && idx == &indexes[i]});
  }
  // The surfaces are needed no more: the indexes hold exact copies (a
  // winding tree the mask builds takes its triangles from there). Freed
  // before the refinement's peak; `surfaces` keeps its count.
  for (Surface& s : surfaces) s = Surface{};
  for (Surface& s : swept) s = Surface{};

  opt.boxes = cfg.boxes;
  opt.balance = cfg.balance;
  opt.criterion = cfg.criterion;
  opt.memory_limit = memory_limit;
  opt.origin = f.config;
  RefineResult res;
  timed("refine", [&] {
    const ProgressFn pr = [&](const std::string& s, double x) { progress(s, x); };
    // A generated box's adjacency comes from its grid, unless its cells
    // may have been reoriented for the in-plane split (prepare_extruded).
    if (cfg.cartesian && cfg.balance && opt.split != SplitKind::InPlane)
      res = refine(std::move(mesh), cartesian_adjacency(*cfg.cartesian), targets, opt, pr);
    else
      res = refine(std::move(mesh), targets, opt, pr);
  });
  progress.done();
  // Only a polyMesh is written from the midpoint maps and the adjacency (its
  // faces are cut at hanging nodes); the mask reads the adjacency. What no
  // later stage reads goes now, before the mask's arrays, which then reuse
  // its memory.
  bool poly = false;
  for (std::size_t i = 0; i < cfg.outputs.size(); ++i) poly = poly || cfg.output_format(i) == Format::PolyMesh;
  if (!poly) res.midpoints = Midpoints{};
  else if (cfg.balance) res.midpoints = midpoints_of_masters(res.interfaces);
  if (!poly && !cfg.mask) res.adjacency = Adjacency{};

  const NativeMeta meta{cfg.to_toml(), IMMERSE_VERSION, cfg.sync};
  std::vector<std::string> body_names;
  for (const BodyConfig& b : cfg.bodies) body_names.push_back(b.name);
  // Faces more than one level apart are in no interface table: a polyMesh
  // built from the tables would have holes. Checked before anything is written.
  for (std::size_t i = 0; i < cfg.outputs.size(); ++i)
    if (cfg.output_format(i) == Format::PolyMesh && res.unbalanced_faces > 0)
      throw OutputError(cfg.outputs[i], "a polyMesh needs the 2:1 balance (" + std::to_string(res.unbalanced_faces) +
                                            " faces join cells more than one level apart; drop --no-balance)");

  // The immersed geometry on the refined mesh: mask and signed distance,
  // the first output beside it when that is the native file.
  std::unique_ptr<Mask> mask;
  WriteBesideMask beside_mask;
  if (cfg.mask && !surfaces.empty() && !cfg.outputs.empty() && cfg.output_format(0) == Format::Native)
    beside_mask.start(cfg.outputs[0], res, meta);
  if (cfg.mask && !surfaces.empty()) {
    timed("mask and distance", [&] {
      progress("mask and distance", 0.0);
      // The winding-number trees are built by the mask when it needs them.
      std::vector<BodyQueries> q;
      for (std::size_t i = 0; i < surfaces.size(); ++i) {
        // The refinement's cut tests, where it ran them (a body at one
        // position: its index is this one; body_cut has a place per body).
        q.push_back({&indexes[i], placed_winding[i], closed[i] != 0, nullptr,
                     targets[i].cut_for_mask ? std::span<const std::uint8_t>(res.body_cut[i])
                                             : std::span<const std::uint8_t>()});
      }
      // Every body refined the mesh to its level: no cell below the lowest is cut.
      int uncut_below = INT_MAX;
      for (const BodyConfig& b : cfg.bodies) uncut_below = std::min(uncut_below, b.level);
      MaskOptions mo{cfg.distance, cfg.distance_cutoff, cfg.solid_fraction, uncut_below};
      for (std::size_t i = 0; i < q.size(); ++i)
        if (!q[i].cut.empty()) mo.t_cut_before += res.t_body_cut[i];
      // Without a polyMesh to write, the mask takes the adjacency over and
      // frees it after its last read.
      mask = std::make_unique<Mask>(
          poly ? compute_mask(res.mesh, res.interfaces, q, mo, res.adjacency.code.empty() ? nullptr : &res.adjacency)
               : compute_mask(res.mesh, res.interfaces, q, mo, std::move(res.adjacency)));
      res.body_cut.clear();
      progress.done();
    });
    if (beside_mask.started()) beside_mask.ready(mask.get());
    Index in_cells = 0;
    for (std::uint8_t x : mask->cell_inside) in_cells += x;
    char line[400];
    std::snprintf(line, sizeof line,
                  "mask: %lld cells inside bodies; %lld cut cells (%.3f s), %lld regions, %lld winding queries "
                  "(%.3f s, %.0f queries/s), %lld points by crossings; labels %.0f points/s; distance %.3f s "
                  "(%.0f points/s)",
                  (long long)in_cells, (long long)mask->cut_cells, mask->t_cut, (long long)mask->regions,
                  (long long)mask->winding_queries, mask->t_label,
                  mask->t_label > 0 ? double(mask->winding_queries) / mask->t_label : 0.0,
                  (long long)mask->crossing_points,
                  mask->t_cut + mask->t_label > 0
                      ? double(res.mesh.num_cells() + res.mesh.num_nodes()) / (mask->t_cut + mask->t_label)
                      : 0.0,
                  mask->t_distance,
                  mask->t_distance > 0 ? double(res.mesh.num_cells() + res.mesh.num_nodes()) / mask->t_distance : 0.0);
    notes.push_back(line);
    if (!mask->solid_fraction.empty()) {
      std::snprintf(line, sizeof line, "solid fraction: %lld winding queries in cut cells (%.2f s)",
                    (long long)mask->fraction_queries, mask->t_fraction);
      notes.push_back(line);
    }
  }

  struct Written {
    std::string path;
    Format format;
    double seconds;
    bool beside_mask = false;
  };
  std::vector<Written> written;
  // The summary's pass over the cells runs beside the (serial) write.
  MeshTally tally;
  tbb::task_group beside;
  if (!f.quiet) beside.run([&] { tally = tally_mesh(res.mesh); });
  struct Join {
    tbb::task_group& g;
    ~Join() { g.wait(); }  // also when a writer throws: the pass reads res
  } join{beside};
  // "write" is what the writes add after the mask: the part of the first
  // file written beside it is in "mask and distance" (its own time is in
  // the list of files written).
  timed("write", [&] {
    std::size_t first = 0;
    if (beside_mask.started()) {
      const double secs = beside_mask.finish();
      written.push_back({cfg.outputs[0], Format::Native, secs, true});
      first = 1;
    }
    for (std::size_t i = first; i < cfg.outputs.size(); ++i) {
      const std::string& o = cfg.outputs[i];
      const Format fmt = cfg.output_format(i);
      progress("writing " + o, 0.0);
      const auto t0 = clock::now();
      switch (fmt) {
        case Format::Native: write_native_h5(o, res.mesh, res.interfaces, meta, mask.get()); break;
        case Format::Fsdm: write_fsdm(o, res.mesh, res.interfaces, meta, mask.get()); break;
        case Format::Cgns: write_cgns(o, res.mesh, res.interfaces, meta, mask.get()); break;
        case Format::Msh: write_msh(o, res.mesh, res.interfaces, meta); break;
        case Format::PolyMesh:
          write_polymesh(o, res.mesh, res.interfaces, res.midpoints, meta, mask.get(), body_names,
                         res.adjacency.code.empty() ? nullptr : &res.adjacency);
          break;
      }
      progress.done();
      written.push_back({o, fmt, std::chrono::duration<double>(clock::now() - t0).count()});
    }
  });
  if (!f.quiet) {
    std::printf("input cells %lld -> output cells %lld\n", (long long)cells_in,
                (long long)res.mesh.num_cells());
    beside.wait();
    print_summary(res, tally, stages, notes);
    for (const auto& [o, fmt, secs, by_mask] : written) {
      std::error_code ec;
      std::uintmax_t bytes = 0;
      if (std::filesystem::is_directory(o, ec)) {
        for (const auto& e : std::filesystem::recursive_directory_iterator(o, ec))
          if (e.is_regular_file()) bytes += e.file_size();
      } else {
        bytes = std::filesystem::file_size(o, ec);
      }
      std::printf("wrote %-40s %-8s %8.3f s %10.1f MiB%s\n", o.c_str(), format_name(fmt), secs,
                  double(bytes) / (1 << 20), by_mask ? " (its mesh beside the mask)" : "");
    }
  }
  return kOk;
}

int run_info(const std::string& path) {
  const NativeSummary s = read_native_summary(path);
  static const std::map<int, const char*> names{{4, "TETRA4"}, {5, "HEXA8"}, {6, "PRISM6"}, {7, "PYRA5"}};
  std::printf("%s: immerse format version %lld\n", path.c_str(), (long long)s.version);
  std::printf("nodes %lld, cells %lld, boundary faces %lld\n", (long long)s.nodes,
              (long long)s.cells, (long long)s.boundary_faces);
  std::printf("interfaces Tri4Tri %lld, Quad4Quad %lld, Quad2Quad %lld\n", (long long)s.tri4tri,
              (long long)s.quad4quad, (long long)s.quad2quad);
  std::printf("cells by type and level\n");
  for (const auto& [k, n] : s.cells_by_type_level) {
    auto it = names.find(k.first);
    std::printf("  %-7s level %2d: %lld\n", it == names.end() ? "?" : it->second, k.second, (long long)n);
  }
  std::printf("boundary patches\n");
  for (const auto& [tag, p] : s.patches)
    std::printf("  %4d %-24s %lld faces\n", tag, p.first.c_str(), (long long)p.second);
  return kOk;
}

// A value such as "-.5,0,0,1,1,1" after --box would be read as an option;
// join values that start with a minus sign to their option
// ("--box=-.5,0,...") so that negative numbers work however they are written.
std::vector<std::string> join_negative_values(int argc, char** argv) {
  static const std::set<std::string> takes_list{"--box", "--cartesian", "--cells", "--level", "--box-level"};
  static const std::set<std::string> placement{"--rotate", "--translate", "--scale"};
  std::vector<std::string> out;
  int stl = -1;  // index of the last --stl, to which a placement flag belongs
  for (int i = 1; i < argc; ++i) {
    std::string a = argv[i];
    // "--flag=value" is the same as "--flag value".
    std::string value;
    bool joined = false;
    if (const auto eq = a.find('='); a.rfind("--", 0) == 0 && eq != std::string::npos) {
      value = a.substr(eq + 1);
      a = a.substr(0, eq);
      joined = true;
    }
    if (a == "--stl") ++stl;
    if (placement.count(a) && (joined || i + 1 < argc)) {
      if (stl < 0) throw InputError("", a + " must follow the --stl it places");
      out.push_back(a + "=" + std::to_string(stl) + ":" + (joined ? value : std::string(argv[++i])));
      continue;
    }
    if (joined) {
      out.push_back(a + "=" + value);
      continue;
    }
    if (takes_list.count(a) && i + 1 < argc) {
      const std::string v = argv[i + 1];
      if (v.size() > 1 && v[0] == '-' && (std::isdigit((unsigned char)v[1]) || v[1] == '.')) {
        out.push_back(a + "=" + v);
        ++i;
        continue;
      }
    }
    out.push_back(a);
  }
  return out;
}

int main_impl(int argc, char** argv) {
  CLI::App app{"immerse: refine a hybrid Gmsh mesh around immersed STL bodies, 2:1 balanced, "
               "with Tri4Tri/Quad4Quad hanging-face interfaces"};
  app.set_version_flag("--version", std::string("immerse ") + IMMERSE_VERSION);
  app.require_subcommand(1);
  Flags f;
  CLI::App* refine = app.add_subcommand("refine", "refine a background mesh and write it");
  refine->add_option("config", f.config, "case file (TOML), see docs/config.md");
  refine->add_option("--mesh", f.mesh, "background mesh: Gmsh .msh (2.2/4.1) or .geo");
  refine->add_option("--cartesian", f.cartesian, "built-in box background: xmin,ymin,zmin,xmax,ymax,zmax");
  refine->add_option("--cells", f.cells, "cell counts of the built-in box: nx,ny,nz");
  refine->add_option("--stl", f.stl, "body surface (STL); repeat for more bodies");
  refine->add_option("--level", f.level, "level of the body given by the matching --stl");
  refine->add_option("--scale", f.scale, "scale the preceding --stl about its origin (first)");
  refine->add_option("--rotate", f.rotate, "rotate the preceding --stl: ax,ay,az,px,py,pz,degrees (second)");
  refine->add_option("--translate", f.translate, "translate the preceding --stl: x,y,z (last)");
  refine->add_option("--box", f.box, "refinement box xmin,ymin,zmin,xmax,ymax,zmax; repeatable");
  refine->add_option("--box-level", f.box_level, "level of the matching --box");
  refine->add_option("--extruded", f.extruded, "one-layer extruded mesh: auto (default), none, x, y or z");
  refine->add_option("--criterion", f.criterion, "body test: exact (default) or bbox (the paper's)");
  refine->add_flag("--no-balance", f.no_balance, "skip the 2:1 balance (diagnostics only)");
  refine->add_option("-o,--output", f.outputs,
                     "output: .h5, .fsdm.h5, .cgns, .msh or a path ending in polyMesh; repeatable");
  refine->add_option("--format", f.format, "format of every output: native, fsdm, cgns, msh, polymesh");
  refine->add_option("--threads", f.threads, "worker threads (default: all cores)");
  refine->add_flag("--no-sync", f.no_sync,
                   "do not flush outputs to the disk before renaming them (for scratch meshes: a power loss "
                   "may leave a truncated file)");
  refine->add_flag("--no-mask", f.no_mask, "skip the inside/outside mask and the distance");
  refine->add_flag("--no-distance", f.no_distance, "skip the signed distance");
  refine->add_flag("--solid-fraction", f.solid_fraction, "write each cell's volume fraction inside bodies");
  refine->add_option("--distance-cutoff", f.distance_cutoff, "bound the distance query to this radius")
      ->check(CLI::PositiveNumber);
  refine->add_option("--memory-limit", f.memory_limit,
                     "GiB the refined mesh may take (default: the available memory)")
      ->check(CLI::PositiveNumber);
  refine->add_flag("-q,--quiet", f.quiet, "no progress or summary");
  // Repeatable options take one value per occurrence and accumulate; the
  // others may be given once.
  for (const char* name : {"--stl", "--level", "--box", "--box-level", "--output", "--rotate", "--translate", "--scale"})
    refine->get_option(name)->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)->allow_extra_args(false);
  for (const char* name : {"config", "--mesh", "--cartesian", "--cells", "--criterion", "--threads", "--format",
                           "--distance-cutoff", "--extruded", "--memory-limit"})
    refine->get_option(name)->multi_option_policy(CLI::MultiOptionPolicy::Throw);
  refine->get_option("--threads")->check(CLI::NonNegativeNumber);
  std::string info_path;
  CLI::App* info = app.add_subcommand("info", "print the summary of a written mesh");
  info->add_option("file", info_path, "an immerse .h5 file")->required();

  std::vector<std::string> args = join_negative_values(argc, argv);
  std::reverse(args.begin(), args.end());  // CLI11 takes them in reverse order
  try {
    app.parse(args);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? kOk : kUsage;
  }
  if (*refine) return run_refine(f);
  return run_info(info_path);
}

}  // namespace
}  // namespace immerse

int main(int argc, char** argv) {
  using namespace immerse;
  tune_malloc(argv);
  try {
    return main_impl(argc, argv);
  } catch (const InputError& e) {
    std::fprintf(stderr, "immerse: error: %s\n", e.what());
    return kInput;
  } catch (const OutputError& e) {
    std::fprintf(stderr, "immerse: error: %s\n", e.what());
    return kOutput;
  } catch (const InternalError& e) {
    std::fprintf(stderr, "immerse: %s (please report this with the input)\n", e.what());
    return kInternal;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "immerse: error: out of memory\n");
    return kInput;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "immerse: internal error: %s\n", e.what());
    return kInternal;
  }
}
