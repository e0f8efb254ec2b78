#include "app/report.hpp"

#include <sys/resource.h>
#include <unistd.h>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <map>

#include "mesh/measures.hpp"

namespace immerse {

Progress::Progress(bool quiet) : tty_(!quiet && isatty(STDERR_FILENO)) {}

void Progress::operator()(const std::string& stage, double fraction) {
  if (!tty_) return;
  std::fprintf(stderr, "\r\033[K  %-28s %3d%%", stage.c_str(), int(std::lround(100 * fraction)));
  std::fflush(stderr);
  active_ = true;
}

void Progress::done() {
  if (tty_ && active_) std::fprintf(stderr, "\r\033[K");
  active_ = false;
}

std::size_t peak_memory_bytes() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return std::size_t(u.ru_maxrss) * 1024;  // Linux reports KiB
}

MeshTally tally_mesh(const Mesh& m) {
  return tbb::parallel_reduce(
      tbb::blocked_range<Index>(0, m.num_cells(), 4096), MeshTally{},
      [&](const tbb::blocked_range<Index>& rg, MeshTally t) {
        for (Index c = rg.begin(); c < rg.end(); ++c) {
          ++t.by[m.level[c]][int(m.type[c])];
          t.maxl = std::max<int>(t.maxl, m.level[c]);
          const double v = std::fabs(cell_volume(m, c));  // the cube root once, at the end
          t.vmin = std::min(t.vmin, v);
          t.vmax = std::max(t.vmax, v);
        }
        return t;
      },
      [](MeshTally a, const MeshTally& b) {
        for (int l = 0; l < 128; ++l)
          for (int t = 0; t < 4; ++t) a.by[l][t] += b.by[l][t];
        a.maxl = std::max(a.maxl, b.maxl);
        a.vmin = std::min(a.vmin, b.vmin);
        a.vmax = std::max(a.vmax, b.vmax);
        return a;
      });
}

void print_summary(const RefineResult& r, const MeshTally& tally, const std::vector<StageTime>& stages,
                   const std::vector<std::string>& notes) {
  const Mesh& m = r.mesh;
  const int maxl = tally.maxl;
  const double hmin = std::cbrt(tally.vmin), hmax = std::cbrt(tally.vmax);
  std::printf("\ncells by level and type\n  %5s %10s %10s %10s %10s %12s\n", "level", "TETRA4",
              "PYRA5", "PRISM6", "HEXA8", "total");
  long long tot[4] = {0, 0, 0, 0};
  for (int l = 0; l <= maxl; ++l) {
    long long row = 0;
    std::printf("  %5d", l);
    for (int t = 0; t < 4; ++t) {
      const long long n = tally.by[l][t];
      tot[t] += n;
      row += n;
      std::printf(" %10lld", n);
    }
    std::printf(" %12lld\n", row);
  }
  std::printf("  %5s %10lld %10lld %10lld %10lld %12lld\n", "all", tot[0], tot[1], tot[2], tot[3],
              (long long)m.num_cells());

  std::printf("\nnodes %lld, boundary faces %zu, interfaces Tri4Tri %zu, Quad4Quad %zu, Quad2Quad %zu\n",
              (long long)m.num_nodes(), m.boundary.size(), r.interfaces.tri4tri.size(),
              r.interfaces.quad4quad.size(), r.interfaces.quad2quad.size());
  std::printf("cell size (cube root of volume): min %.4g, max %.4g\n", hmin, hmax);
  if (r.unbalanced_faces)
    std::printf("faces more than one level apart (balance off): %lld\n",
                (long long)r.unbalanced_faces);

  std::printf("\npasses\n  %4s %-5s %11s %10s %10s %12s %8s %8s %8s %8s\n", "pass", "kind",
              "queried", "flagged", "balance", "cells", "flag s", "bal s", "split s", "iface s");
  for (const PassReport& p : r.passes)
    std::printf("  %4d %-5s %11lld %10lld %10lld %12lld %8.3f %8.3f %8.3f %8.3f\n", p.pass,
                p.stage.c_str(), (long long)p.candidates, (long long)p.flagged,
                (long long)p.balanced, (long long)p.cells, p.t_flag, p.t_balance, p.t_split,
                p.t_interfaces);
  std::printf("\nstages\n");
  double total = 0;
  for (const StageTime& s : stages) {
    std::printf("  %-22s %9.3f s\n", s.name.c_str(), s.seconds);
    total += s.seconds;
  }
  const std::size_t peak = peak_memory_bytes();
  std::printf("  %-22s %9.3f s\n", "total", total);
  std::printf("peak memory %.1f MiB (%.0f bytes per output cell)\n", double(peak) / (1 << 20),
              m.num_cells() ? double(peak) / double(m.num_cells()) : 0.0);
  for (const std::string& n : notes) std::printf("%s\n", n.c_str());
}

}  // namespace immerse
