#include "geometry/placement.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace immerse {
namespace {

// Moves every point of `s` in place, from all threads (a large surface's
// fresh pages are faulted in by both cores; each point's arithmetic is its
// own, so the result does not depend on the threads).
void place_in_place(Surface& s, const Placement& p) {
  const double len = std::sqrt(p.axis[0] * p.axis[0] + p.axis[1] * p.axis[1] + p.axis[2] * p.axis[2]);
  if (!(len > 0)) throw InputError(s.file, "placement: the rotation axis is zero");
  const double k[3] = {p.axis[0] / len, p.axis[1] / len, p.axis[2] / len};
  const double th = p.angle * std::numbers::pi / 180, c = std::cos(th), sn = std::sin(th);
  // Rodrigues' rotation matrix.
  const double R[3][3] = {{c + k[0] * k[0] * (1 - c), k[0] * k[1] * (1 - c) - k[2] * sn, k[0] * k[2] * (1 - c) + k[1] * sn},
                          {k[1] * k[0] * (1 - c) + k[2] * sn, c + k[1] * k[1] * (1 - c), k[1] * k[2] * (1 - c) - k[0] * sn},
                          {k[2] * k[0] * (1 - c) - k[1] * sn, k[2] * k[1] * (1 - c) + k[0] * sn, c + k[2] * k[2] * (1 - c)}};
  // Finite inputs can still overflow (a huge scale or offset): the trees
  // and the exact tests need finite corners, so such a placement is the
  // input's fault, reported as one.
  std::atomic<bool> overflow{false};
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.size(), 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    bool finite = true;
    for (std::size_t t = r.begin(); t < r.end(); ++t) {
      double* v = &s.tri[9 * t];
      for (int corner = 0; corner < 3; ++corner, v += 3) {
        double x[3];
        for (int d = 0; d < 3; ++d) x[d] = p.scale * v[d] - p.point[d];
        for (int d = 0; d < 3; ++d) {
          v[d] = R[d][0] * x[0] + R[d][1] * x[1] + R[d][2] * x[2] + p.point[d] + p.translate[d];
          finite = finite && std::isfinite(v[d]);
        }
      }
      // A negative scale would turn the surface inside out: keep it outward.
      if (p.scale < 0)
        for (int d = 0; d < 3; ++d) std::swap(s.tri[9 * t + 3 + d], s.tri[9 * t + 6 + d]);
    }
    if (!finite) overflow.store(true, std::memory_order_relaxed);
  });
  if (overflow.load())
    throw InputError(s.file, "placement: a placed coordinate is not finite (the scale, rotation point or translation is too large)");
}

}  // namespace

Surface place(const Surface& s, const Placement& p) {
  Surface out;  // a copy, its large array copied from all threads
  out.file = s.file;
  out.degenerate = s.degenerate;
  out.binary = s.binary;
  out.tri.resize(s.tri.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, s.tri.size(), 1 << 16), [&](const tbb::blocked_range<std::size_t>& r) {
    std::copy(s.tri.begin() + r.begin(), s.tri.begin() + r.end(), out.tri.begin() + r.begin());
  });
  place_in_place(out, p);
  return out;
}

Surface place(Surface&& s, const Placement& p) {
  place_in_place(s, p);
  return std::move(s);
}

Surface place_all(const Surface& s, const std::vector<Placement>& ps) {
  if (ps.empty()) return s;
  Surface out = place(s, ps[0]);
  for (std::size_t i = 1; i < ps.size(); ++i) {
    const Surface t = place(s, ps[i]);
    out.tri.insert(out.tri.end(), t.tri.begin(), t.tri.end());
  }
  return out;
}

std::vector<Placement> sweep(const Placement& base, const std::string& parameter, double from, double to,
                             int steps) {
  if (steps < 1) throw InputError("", "sweep: steps must be at least 1");
  std::vector<Placement> out;
  for (int i = 0; i < steps; ++i) {
    const double v = steps == 1 ? from : from + (to - from) * double(i) / double(steps - 1);
    // The same rules as a placement written out (to - from may overflow).
    if (!std::isfinite(v)) throw InputError("", "sweep: 'to' - 'from' is not finite");
    if (parameter == "scale" && !(v > 0)) throw InputError("", "sweep: every scale must be positive");
    Placement p = base;
    if (parameter == "angle") p.angle = v;
    else if (parameter == "scale") p.scale = v;
    else if (parameter == "translate_x") p.translate[0] = v;
    else if (parameter == "translate_y") p.translate[1] = v;
    else if (parameter == "translate_z") p.translate[2] = v;
    else throw InputError("", "sweep: unknown parameter '" + parameter + "' (angle, scale, translate_x/y/z)");
    out.push_back(p);
  }
  return out;
}

}  // namespace immerse
