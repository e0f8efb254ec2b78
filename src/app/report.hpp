// Terminal output of a run: progress while stages run (only on a terminal)
// and the closing summary with counts and timings.
#pragma once
#include <array>
#include <cmath>
#include <string>
#include <vector>

#include "refine/pipeline.hpp"

namespace immerse {

struct StageTime {
  std::string name;
  double seconds;
};

class Progress {
public:
  explicit Progress(bool quiet);
  void operator()(const std::string& stage, double fraction);
  void done();

private:
  bool tty_;
  bool active_ = false;
};

// Peak resident memory of this process, bytes.
std::size_t peak_memory_bytes();

// Cells per (level, type) and the range of their volumes: one parallel
// pass over the cells, which the command runs beside the write (the write
// is serial and leaves the other cores idle).
struct MeshTally {
  std::array<std::array<long long, 4>, 128> by{};  // [level][type]
  int maxl = 0;
  double vmin = INFINITY, vmax = 0;
};
MeshTally tally_mesh(const Mesh& m);

void print_summary(const RefineResult& r, const MeshTally& tally, const std::vector<StageTime>& stages,
                   const std::vector<std::string>& notes);

}  // namespace immerse
