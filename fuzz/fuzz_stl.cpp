// Fuzz target: the STL reader (ASCII and binary). Only InputError may come
// out; a surface it accepts must hold what surface.hpp promises.
#include <cmath>
#include <cstdio>
#include <cstdlib>

#include "core/error.hpp"
#include "fuzz_input.hpp"
#include "geometry/surface.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = fuzz::write_input(data, size, "input.stl");
  try {
    const immerse::Surface s = immerse::read_stl(path);
    if (s.size() == 0 || s.tri.size() % 9 != 0) fuzz::broken("accepted a surface without whole triangles");
    for (double x : s.tri)
      if (!std::isfinite(x)) fuzz::broken("accepted a non-finite coordinate");
    if (s.binary && size != 84 + 50 * std::size_t(s.size() + s.degenerate))
      fuzz::broken("binary size does not match the triangles read");
  } catch (const immerse::InputError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: unexpected exception: %s\n", e.what());
    std::abort();
  }
  return 0;
}
