// One randomized case end to end: background, distortion, refinement, mask,
// and every invariant of the output, checked independently of the code
// under test. Violations come back as messages, so that a failing case can be
// shrunk (random_cases.hpp) before the test reports it.
#pragma once
#include <memory>
#include <string>
#include <vector>

#include "geometry/mask.hpp"
#include "refine/pipeline.hpp"
#include "support/random_cases.hpp"

namespace immerse::test {

struct CaseRun {
  Mesh input;  // the background as refined (distorted)
  std::vector<AnalyticBody> bodies;
  std::vector<std::unique_ptr<BodyIndex>> indices;
  std::vector<std::unique_ptr<WindingNumber>> windings;
  RefineResult result;
  Mask mask;
};

// Builds and runs case `c`; throws what the pipeline throws.
CaseRun run_case(const RandomCase& c, const std::string& dir);

// Every invariant of `r`'s output, one message per violation (at most ~30).
std::vector<std::string> check_case(const RandomCase& c, const CaseRun& r);

struct CaseOutcome {
  std::vector<std::string> violations;  // empty: passed
  Index cells_in = 0, cells_out = 0;
  double seconds = 0;
};

// run_case + check_case in a temporary directory; an exception (from Gmsh,
// the reader or the pipeline) is a violation too.
CaseOutcome try_case(const RandomCase& c);

}  // namespace immerse::test
