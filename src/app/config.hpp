// A refinement case: what `immerse refine` reads from case.toml and/or the
// command line. docs/config.md documents every key.
#pragma once
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "geometry/body_index.hpp"
#include "geometry/placement.hpp"
#include "io/mesh_input.hpp"
#include "io/writers.hpp"
#include "refine/pipeline.hpp"

namespace immerse {

inline constexpr int kMaxLevel = 30;

struct BodyConfig {
  std::string name;
  std::string file;
  int level = 0;
  // Where the body is: one placement, or several (the mesh is refined around
  // all of them; the mask and distance use the first). Empty: as in the file.
  std::vector<Placement> placements;
  std::vector<Band> bands;
  int inside_level = 0;
};

struct Config {
  std::string mesh;                        // background mesh file (.msh/.geo)
  std::optional<CartesianSpec> cartesian;  // or the built-in box
  std::vector<BodyConfig> bodies;
  std::vector<BoxRegion> boxes;
  bool balance = true;
  Criterion criterion = Criterion::Exact;
  std::string extruded = "auto";           // "auto", "none", "x", "y" or "z": in-plane refinement
  double memory_limit = 0;                 // GiB the refined mesh may take; 0 = the available memory
  bool mask = true;                        // inside/outside labels (when there are bodies)
  bool distance = true;                    // signed distance (with the mask)
  double distance_cutoff = INFINITY;       // |distance| beyond is reported as the cutoff
  bool solid_fraction = false;             // per-cell volume fraction inside bodies
  std::vector<std::string> outputs;
  std::string format;                      // overrides the format of every output ("" = by path)
  bool sync = true;                        // flush each output to the disk before its rename (NativeMeta::durable)

  // The format of output i (from `format`, else from its path).
  Format output_format(std::size_t i) const;

  // The effective configuration as TOML (stored in outputs): paths from the
  // case file resolved against its folder, paths from flags as typed.
  std::string to_toml() const;
};

// The accepted values of refinement.criterion / --criterion and of
// refinement.extruded / --extruded; false for anything else.
bool parse_criterion(const std::string& s, Criterion& out);
bool valid_extruded(const std::string& s);

// Parses case.toml. Relative paths are taken relative to the file's folder.
// Unknown keys, wrong types and nonsensical values raise InputError naming
// the file, the key and the line.
Config load_config(const std::string& path);

// Checks the values that both the file and the flags can set, and that every
// output can be created (before any work is done).
void validate(const Config& c, const std::string& origin);

}  // namespace immerse
