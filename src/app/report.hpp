// Terminal output of a run: progress while stages run (only on a terminal)
// and the closing summary with counts and timings.
#pragma once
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

void print_summary(const RefineResult& r, const std::vector<StageTime>& stages,
                   const std::vector<std::string>& notes);

}  // namespace immerse
