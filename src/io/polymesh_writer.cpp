// OpenFOAM polyMesh output with exact hanging nodes.
//
// Faces, as OpenFOAM's own refinement (hexRef8) represents a 2:1 mesh:
//  - a conforming face between two cells: one face;
//  - a Tri4Tri/Quad4Quad interface: the coarse (master) cell owns the four
//    sub-faces, each shared with one slave cell; the master face itself is
//    not written;
//  - a boundary face: one face, in the patch of its tag.
// Every face then lists, along each of its edges, the nodes that split that
// edge (recursively: an edge can be split more than once where cells of
// levels l and l+2 meet at an edge), so every cell edge is used exactly twice
// and every cell is closed.
//
// Order: internal faces upper-triangular (by owner, then neighbour), then the
// boundary faces patch by patch. The normal of a face points from owner to
// neighbour (out of the domain for boundary faces). ASCII files. With a mask,
// cellZones has one zone per body.
//
// Faces come cell by cell from the refinement's adjacency (each cell's own
// faces sorted by neighbour is already the upper-triangular order), so there
// is no global face search or sort, and the text is formatted in parallel,
// in fixed chunks written in order.
#include <fcntl.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "refine/adjacency.hpp"
#include "io/writers.hpp"

namespace immerse {
namespace {

namespace fs = std::filesystem;

// One polyMesh face before the split edges are expanded.
struct Face {
  Index neighbour;  // -1 on the boundary
  CellFace from;    // the cell face whose node order is written
  bool reversed;    // write `from`'s nodes in reverse order
};

// The internal faces that cell c owns (those to higher-numbered cells), by
// neighbour then `from`: the upper-triangular order, cell by cell.
//  - conforming: the face of the lower cell;
//  - interface: each slave face, between slave and master, as the slave
//    sees it (reversed when the master owns it).
void owned_faces(const Adjacency& adj, const Interfaces& ifs, const Mesh& m, Index c, std::vector<Face>& out) {
  out.clear();
  for (int f = 0; f < shape(m.type[c]).faces; ++f) {
    const Index e = adj.at(c, f);
    if (e >= 0) {
      if (cf_cell(e) > c) out.push_back({cf_cell(e), pack_cf(c, f), false});
    } else if (Adjacency::is_slave(e)) {
      if (cf_cell(Adjacency::master_of(e)) > c) out.push_back({cf_cell(Adjacency::master_of(e)), pack_cf(c, f), false});
    } else if (Adjacency::is_master(e)) {
      const InterfaceTable& t = ifs.table(Adjacency::kind_of(e));
      const std::size_t row = std::size_t(Adjacency::row_of(e));
      for (int s = 0; s < t.slaves_per_row; ++s)
        if (const Index sc = t.slave_cell(row, s); sc > c)
          out.push_back({sc, pack_cf(sc, t.slave_face(row, s)), true});
    }
  }
  std::sort(out.begin(), out.end(), [](const Face& x, const Face& y) {
    return x.neighbour != y.neighbour ? x.neighbour < y.neighbour : x.from < y.from;
  });
}

// Text in OpenFOAM's ASCII forms: integers, and doubles in their shortest
// exact form.
struct Text {
  std::string s;
  Text& operator<<(const std::string& v) { s += v; return *this; }
  Text& operator<<(const char* v) { s += v; return *this; }
  Text& operator<<(char c) { s += c; return *this; }
  Text& operator<<(Index v) {
    char tmp[24];
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    s.append(tmp, r.ptr);
    return *this;
  }
  Text& operator<<(double v) {
    char tmp[32];
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    s.append(tmp, r.ptr);
    return *this;
  }
};

// A file with the FoamFile header, written in pieces of text.
class FoamFile {
public:
  FoamFile(const fs::path& p, const char* cls, const char* object, const std::string& note = "")
      : path_(p), out_(p, std::ios::binary) {
    if (!out_) throw OutputError(p.string(), "cannot create file");
    Text h;
    h << "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       " << cls << ";\n";
    if (!note.empty()) h << "    note        \"" << note << "\";\n";
    h << "    location    \"constant/polyMesh\";\n    object      " << object << ";\n}\n\n";
    write(h.s);
  }
  void write(const std::string& s) { out_.write(s.data(), std::streamsize(s.size())); }
  FoamFile& operator<<(const Text& t) {
    write(t.s);
    return *this;
  }
  void close() {
    out_.close();
    if (!out_) throw OutputError(path_.string(), "write failed");
  }

private:
  fs::path path_;
  std::ofstream out_;
};

// Formats items [0, n) in parallel, in fixed chunks, into one text per file,
// and writes the chunks in order; `batch` chunks at a time bound the text
// held in memory. Several files: one walk over the items serves them all.
// A batch is a few chunks a thread (the text does not depend on it): 32
// chunks of 65,536 points held 120 MB of text, on the heap, above the level-6
// case's peak.
template <std::size_t N, class Format>
void write_chunked(const std::array<FoamFile*, N>& files, Index n, Index chunk, Format&& format) {
  const Index batch = std::max<Index>(8, 2 * Index(tbb::this_task_arena::max_concurrency()));
  const Index nchunks = (n + chunk - 1) / chunk;
  std::vector<std::array<Text, N>> texts(static_cast<std::size_t>(batch));
  for (Index b = 0; b < nchunks; b += batch) {
    const Index e = std::min(nchunks, b + batch);
    tbb::parallel_for(b, e, [&](Index k) {
      for (Text& t : texts[k - b]) t.s.clear();
      format(texts[k - b], k * chunk, std::min(n, (k + 1) * chunk));
    });
    for (Index k = b; k < e; ++k)
      for (std::size_t i = 0; i < N; ++i) *files[i] << texts[k - b][i];
  }
}
template <class Format>
void write_chunked(FoamFile& f, Index n, Index chunk, Format&& format) {
  write_chunked(std::array<FoamFile*, 1>{&f}, n, chunk,
                [&](std::array<Text, 1>& t, Index a, Index b) { format(t[0], a, b); });
}

// Appends the nodes strictly between a and b along edge (a,b), in order.
void split_edge_nodes(const Midpoints& mids, Index a, Index b, std::vector<Index>& out) {
  const Index mid = mids.edge.find(edge_key(a, b));
  if (mid < 0) return;
  split_edge_nodes(mids, a, mid, out);
  out.push_back(mid);
  split_edge_nodes(mids, mid, b, out);
}

// OpenFOAM words may not hold spaces, quotes, braces or semicolons.
std::string foam_word(const std::string& name) {
  std::string w;
  for (char ch : name) w += (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_' || ch == '-' || ch == '.') ? ch : '_';
  return w.empty() ? "patch" : w;
}

bool is_wall(const std::string& name) {
  std::string l = name;
  std::transform(l.begin(), l.end(), l.begin(), [](unsigned char ch) { return std::tolower(ch); });
  return l.find("wall") != std::string::npos;
}

void write_files(const fs::path& dir, const Mesh& m, const Interfaces& ifs, const Midpoints& mids,
                 const Adjacency& adj, const Mask* mask, const std::vector<std::string>& body_names) {
  const Index nc = m.num_cells();
  // Internal faces, counted per chunk of owners first: the headers give the totals.
  constexpr Index kCells = 4096;
  const Index nchunks = (nc + kCells - 1) / kCells;
  std::vector<Index> chunk_faces(nchunks + 1, 0);
  tbb::parallel_for(Index(0), nchunks, [&](Index k) {
    std::vector<Face> owned;
    for (Index c = k * kCells; c < std::min(nc, (k + 1) * kCells); ++c) {
      owned_faces(adj, ifs, m, c, owned);
      chunk_faces[k + 1] += Index(owned.size());
    }
  });
  for (Index k = 0; k < nchunks; ++k) chunk_faces[k + 1] += chunk_faces[k];
  const Index ninternal = chunk_faces[nchunks];

  // Boundary faces, patch by patch in the order of m.patches.
  std::map<std::int32_t, std::vector<std::size_t>> by_tag;
  for (std::size_t i = 0; i < m.boundary.size(); ++i) by_tag[m.boundary.tag[i]].push_back(i);
  struct PatchRange {
    std::string name;
    bool wall;
    Index start, count;
  };
  std::vector<PatchRange> patches;
  std::vector<std::size_t> boundary;  // boundary face indices in file order
  for (const Patch& p : m.patches) {
    const std::vector<std::size_t>& in = by_tag[p.tag];
    patches.push_back({foam_word(p.name), is_wall(p.name), ninternal + Index(boundary.size()), Index(in.size())});
    boundary.insert(boundary.end(), in.begin(), in.end());
  }
  const Index nfaces = ninternal + Index(boundary.size());
  const std::string note = "nPoints:" + std::to_string(m.num_nodes()) + " nCells:" + std::to_string(nc) +
                           " nFaces:" + std::to_string(nfaces) + " nInternalFaces:" + std::to_string(ninternal);

  {
    FoamFile f(dir / "points", "vectorField", "points", note);
    f << (Text() << m.num_nodes() << "\n(\n");
    // 16,384 points a chunk: about 1 MB of text, as a chunk of faces.
    write_chunked(f, m.num_nodes(), 1 << 14, [&](Text& t, Index a, Index b) {
      for (Index n = a; n < b; ++n) {
        const double* p = m.point(n);
        t << '(' << p[0] << ' ' << p[1] << ' ' << p[2] << ")\n";
      }
    });
    f << (Text() << ")\n");
    f.close();
  }
  // A face's nodes, with the nodes that split its edges.
  auto polygon = [&](Text& t, CellFace from, bool reversed, std::vector<Index>& poly) {
    Index fn[4];
    const int n = face_nodes(m, cf_cell(from), cf_face(from), fn);
    if (reversed) std::reverse(fn, fn + n);
    poly.clear();
    for (int k = 0; k < n; ++k) {
      poly.push_back(fn[k]);
      split_edge_nodes(mids, fn[k], fn[(k + 1) % n], poly);
    }
    t << Index(poly.size()) << '(';
    for (std::size_t k = 0; k < poly.size(); ++k) t << (k ? " " : "") << poly[k];
    t << ")\n";
  };
  {
    // faces, owner and neighbour in one walk over the cells' faces.
    FoamFile faces(dir / "faces", "faceList", "faces", note), owner(dir / "owner", "labelList", "owner", note),
        neighbour(dir / "neighbour", "labelList", "neighbour", note);
    faces << (Text() << nfaces << "\n(\n");
    owner << (Text() << nfaces << "\n(\n");
    neighbour << (Text() << ninternal << "\n(\n");
    write_chunked(std::array<FoamFile*, 3>{&faces, &owner, &neighbour}, nc, kCells,
                  [&](std::array<Text, 3>& t, Index a, Index b) {
                    std::vector<Face> owned;
                    std::vector<Index> poly;
                    for (Index c = a; c < b; ++c) {
                      owned_faces(adj, ifs, m, c, owned);
                      for (const Face& face : owned) {
                        polygon(t[0], face.from, face.reversed, poly);
                        t[1] << c << '\n';
                        t[2] << face.neighbour << '\n';
                      }
                    }
                  });
    write_chunked(std::array<FoamFile*, 2>{&faces, &owner}, Index(boundary.size()), 1 << 16,
                  [&](std::array<Text, 2>& t, Index a, Index b) {
                    std::vector<Index> poly;
                    for (Index i = a; i < b; ++i) {
                      const Index c = m.boundary.cell[boundary[i]];
                      polygon(t[0], pack_cf(c, m.boundary.face[boundary[i]]), false, poly);
                      t[1] << c << '\n';
                    }
                  });
    for (FoamFile* f : {&faces, &owner, &neighbour}) {
      *f << (Text() << ")\n");
      f->close();
    }
  }
  {
    FoamFile f(dir / "boundary", "polyBoundaryMesh", "boundary");
    Text t;
    t << Index(patches.size()) << "\n(\n";
    for (const PatchRange& p : patches) {
      t << "    " << p.name << "\n    {\n        type            " << (p.wall ? "wall" : "patch") << ";\n";
      if (p.wall) t << "        inGroups        List<word> 1(wall);\n";
      t << "        nFaces          " << p.count << ";\n        startFace       " << p.start << ";\n    }\n";
    }
    t << ")\n";
    f << t;
    f.close();
  }
  {
    // One zone per body: the cells whose centre lies inside it (the first
    // body containing it, when bodies overlap).
    FoamFile f(dir / "cellZones", "regIOobject", "cellZones");
    const std::size_t nzones = mask ? body_names.size() : 0;
    f << (Text() << Index(nzones) << "\n(\n");
    for (std::size_t b = 0; b < nzones; ++b) {
      std::vector<Index> cells;
      for (Index c = 0; c < m.num_cells(); ++c)
        if (mask->cell_body[c] == std::int32_t(b)) cells.push_back(c);
      f << (Text() << foam_word(body_names[b]) << "\n{\n    type cellZone;\n    cellLabels List<label> "
                   << Index(cells.size()) << "\n(\n");
      write_chunked(f, Index(cells.size()), 1 << 16, [&](Text& t, Index i0, Index i1) {
        for (Index i = i0; i < i1; ++i) t << cells[i] << '\n';
      });
      f << (Text() << ")\n;\n}\n");
    }
    f << (Text() << ")\n");
    f.close();
  }
}

}  // namespace

void write_polymesh(const std::string& path, const Mesh& m, const Interfaces& ifs, const Midpoints& mids,
                    const NativeMeta& meta, const Mask* mask, const std::vector<std::string>& body_names,
                    const Adjacency* adj) {
  fs::path target = fs::path(path).lexically_normal();
  if (target.filename().empty()) target = target.parent_path();
  std::error_code ec;
  const fs::path parent = fs::absolute(target).parent_path();
  // `-o case/constant/polyMesh` on a fresh case: create constant/, not the case.
  bool created_parent = false;
  if (!fs::is_directory(parent, ec)) {
    if (!fs::is_directory(parent.parent_path(), ec)) throw OutputError(path, "directory does not exist");
    fs::create_directory(parent, ec);
    if (ec) throw OutputError(path, "cannot create " + parent.string() + ": " + ec.message());
    created_parent = true;
  }
  if (fs::exists(target, ec) && !fs::is_directory(target, ec)) throw OutputError(path, "exists and is not a directory");
  remove_stale_temporaries(target.string());
  const fs::path temp = temp_path_for(target.string());
  fs::remove_all(temp, ec);
  if (!fs::create_directory(temp, ec)) throw OutputError(path, "cannot create temporary directory: " + ec.message());
  try {
    if (adj) {
      write_files(temp, m, ifs, mids, *adj, mask, body_names);
    } else {
      const Adjacency found = adjacency_of(m, ifs);
      write_files(temp, m, ifs, mids, found, mask, body_names);
    }
    if (meta.durable)
      for (const auto& e : fs::directory_iterator(temp))
        if (!flush_to_disk(e.path().string())) throw OutputError(path, "cannot flush " + e.path().string());
    // Swap the new directory in atomically when one exists already; the old
    // one ends at the temporary name and is removed.
    if (fs::exists(target, ec)) {
      if (renameat2(AT_FDCWD, temp.c_str(), AT_FDCWD, target.c_str(), RENAME_EXCHANGE) != 0)
        throw OutputError(path, std::string("cannot replace directory: ") + std::strerror(errno));
    } else if (std::rename(temp.c_str(), target.c_str()) != 0) {
      throw OutputError(path, std::string("cannot rename temporary directory: ") + std::strerror(errno));
    }
  } catch (...) {
    fs::remove_all(temp, ec);
    if (created_parent) fs::remove(parent, ec);  // only if still empty
    throw;
  }
  fs::remove_all(temp, ec);
}

}  // namespace immerse
