#include "refine/triangle_lists.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>

#include "core/error.hpp"

namespace immerse {

TriangleLists::Reader::Reader(const TriangleLists& l, Index first)
    : l_(l),
      e_(std::size_t(std::lower_bound(l.entries.begin(), l.entries.end(), first,
                                      [](const Entry& e, Index c) { return e.end() <= c; }) -
                     l.entries.begin())) {}

bool TriangleLists::Reader::find(Index c, std::span<const std::int32_t>& out) {
  while (e_ < l_.entries.size() && l_.entries[e_].end() <= c) ++e_;
  if (e_ == l_.entries.size() || l_.entries[e_].cell > c) return false;
  const Entry& e = l_.entries[e_];
  out = std::span<const std::int32_t>(l_.tri.data() + e.start, std::size_t(e.count));
  return true;
}

TriangleLists TriangleLists::join(std::vector<Part>& parts) {
  TriangleLists out;
  std::vector<std::size_t> ebase(parts.size() + 1, 0), tbase(parts.size() + 1, 0);
  for (std::size_t k = 0; k < parts.size(); ++k) {
    ebase[k + 1] = ebase[k] + parts[k].entries.size();
    tbase[k + 1] = tbase[k] + parts[k].tri.size();
  }
  IMMERSE_VERIFY(tbase.back() <= UINT32_MAX, "triangle lists too long for 32-bit starts");
  out.entries.resize(ebase.back());
  out.tri.resize(tbase.back());
  tbb::parallel_for(std::size_t(0), parts.size(), [&](std::size_t k) {
    std::copy(parts[k].tri.begin(), parts[k].tri.end(), out.tri.begin() + std::ptrdiff_t(tbase[k]));
    for (std::size_t i = 0; i < parts[k].entries.size(); ++i) {
      Entry e = parts[k].entries[i];
      e.start += std::uint32_t(tbase[k]);
      out.entries[ebase[k] + i] = e;
    }
    parts[k] = Part{};
  });
  return out;
}

void TriangleLists::add_missing(const Mesh& m, std::span<const std::uint8_t> split, const BodyIndex& index,
                                int level, Index chunk) {
  const Index nc = m.num_cells();
  const Index nchunks = (nc + chunk - 1) / chunk;
  std::vector<Part> parts(nchunks);
  tbb::parallel_for(Index(0), nchunks, [&](Index k) {
    Reader r(*this, k * chunk);
    std::span<const std::int32_t> have;
    for (Index c = k * chunk; c < std::min(nc, (k + 1) * chunk); ++c) {
      if (!split[c] || m.level[c] + 1 >= level || r.find(c, have)) continue;
      const Index s0 = Index(parts[k].tri.size());
      index.touching(m, c, parts[k].tri);
      parts[k].add(c, s0);
    }
  });
  TriangleLists added = join(parts);
  if (added.entries.empty()) return;
  // Merged in cell order; the new triangles go after the old ones.
  IMMERSE_VERIFY(tri.size() + added.tri.size() <= UINT32_MAX, "triangle lists too long for 32-bit starts");
  const auto base = std::uint32_t(tri.size());
  for (Entry& e : added.entries) e.start += base;
  tri.insert(tri.end(), added.tri.begin(), added.tri.end());
  FillLater<Entry> all(entries.size() + added.entries.size());
  std::merge(entries.begin(), entries.end(), added.entries.begin(), added.entries.end(), all.begin(),
             [](const Entry& a, const Entry& b) { return a.cell < b.cell; });
  entries = std::move(all);
}

TriangleLists TriangleLists::to_children(std::span<const std::uint8_t> split, const SplitMap& map) && {
  TriangleLists out;
  std::size_t n = 0;
  for (const Entry& e : entries) n += split[e.cell];
  out.entries.reserve(n);
  for (const Entry& e : entries)
    if (split[e.cell])
      out.entries.push_back(
          {map.first[e.cell], e.start, e.count, map.first[e.cell + 1] - map.first[e.cell]});
  if (!out.entries.empty()) out.tri = std::move(tri);
  return out;
}

}  // namespace immerse
