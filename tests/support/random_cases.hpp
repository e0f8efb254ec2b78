// Random valid inputs for the whole pipeline: a background (random_meshes),
// a distortion, boxes and bodies (analytic_bodies), all in one value that
// prints as one line and parses back, so that a failing case can be shrunk
// and kept as a regression.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "geometry/body_index.hpp"
#include "support/analytic_bodies.hpp"
#include "support/random_meshes.hpp"

namespace immerse::test {

struct BoxSpec {
  std::array<double, 3> lo{}, hi{};
  int level = 1;
};

struct RandomCase {
  unsigned seed = 0;  // what it was drawn from (informative only)
  MeshSpec mesh;
  double distort = 0;  // distort_interior amount (0: none)
  unsigned distort_seed = 0;
  Criterion criterion = Criterion::Exact;
  bool solid_fraction = false;  // the mask's optional solid fraction (costly)
  std::vector<BoxSpec> boxes;
  std::vector<BodySpec> bodies;
};

RandomCase random_case(unsigned seed);

// One line, "key=v,v,... key=..." (boxes and bodies repeat their key).
std::string to_string(const RandomCase& c);
RandomCase parse_case(const std::string& line);  // throws std::invalid_argument

// Variants of `c` that are each one step simpler: a body or box fewer, a
// level lower, no distortion, rotation or solid fraction, a coarser mesh or
// surface.
std::vector<RandomCase> simpler_cases(const RandomCase& c);

// Greedy shrinking: while some simpler variant still fails, take it.
// `fails` is called at most `budget` times.
RandomCase shrink(const RandomCase& c, const std::function<bool(const RandomCase&)>& fails, int budget = 150);

}  // namespace immerse::test
