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
#include <fcntl.h>
#include <stdio.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>

#include "core/error.hpp"
#include "io/atomic_file.hpp"
#include "mesh/face_match.hpp"
#include "io/writers.hpp"

namespace immerse {
namespace {

namespace fs = std::filesystem;

// One polyMesh face before the split edges are expanded.
struct Face {
  Index owner, neighbour;  // neighbour -1 on the boundary
  CellFace from;           // the cell face whose node order is written
  bool reversed;           // write `from`'s nodes in reverse order
};

// A buffered text writer with the FoamFile header.
class FoamFile {
public:
  FoamFile(const fs::path& p, const char* cls, const char* object, const std::string& note = "")
      : path_(p), out_(p, std::ios::binary) {
    if (!out_) throw OutputError(p.string(), "cannot create file");
    buf_ += "FoamFile\n{\n    version     2.0;\n    format      ascii;\n    class       ";
    buf_ += cls;
    buf_ += ";\n";
    if (!note.empty()) buf_ += "    note        \"" + note + "\";\n";
    buf_ += "    location    \"constant/polyMesh\";\n    object      ";
    buf_ += object;
    buf_ += ";\n}\n\n";
  }
  FoamFile& operator<<(const std::string& s) { buf_ += s; return flush_if_full(); }
  FoamFile& operator<<(const char* s) { buf_ += s; return flush_if_full(); }
  FoamFile& operator<<(char c) { buf_ += c; return flush_if_full(); }
  FoamFile& operator<<(Index v) {
    char tmp[24];
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
    buf_.append(tmp, r.ptr);
    return flush_if_full();
  }
  FoamFile& operator<<(double v) {
    char tmp[32];
    auto r = std::to_chars(tmp, tmp + sizeof tmp, v);  // shortest exact form
    buf_.append(tmp, r.ptr);
    return flush_if_full();
  }
  void close() {
    out_.write(buf_.data(), std::streamsize(buf_.size()));
    buf_.clear();
    out_.close();
    if (!out_) throw OutputError(path_.string(), "write failed");
  }

private:
  FoamFile& flush_if_full() {
    if (buf_.size() > (1u << 20)) {
      out_.write(buf_.data(), std::streamsize(buf_.size()));
      buf_.clear();
    }
    return *this;
  }
  fs::path path_;
  std::ofstream out_;
  std::string buf_;
};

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
                 const Mask* mask, const std::vector<std::string>& body_names) {
  const FaceMatch fm = match_faces(m, true);
  std::vector<Face> faces;
  faces.reserve(fm.pairs.size() + 4 * ifs.size());
  for (const auto& [a, b] : fm.pairs) {
    const bool a_owns = cf_cell(a) < cf_cell(b);
    faces.push_back({std::min(cf_cell(a), cf_cell(b)), std::max(cf_cell(a), cf_cell(b)), a_owns ? a : b, false});
  }
  // Interfaces: each slave face becomes a face between the slave and the master.
  for (const InterfaceTable* t : ifs.all())
    for (std::size_t i = 0; i < t->size(); ++i) {
      const Index master = t->master[2 * i];
      for (int s = 0; s < t->slaves_per_row; ++s) {
        const Index sc = t->slave_cell(i, s);
        const CellFace scf = pack_cf(sc, t->slave_face(i, s));
        // The slave's face points out of the slave: as is when the slave owns.
        faces.push_back({std::min(master, sc), std::max(master, sc), scf, master < sc});
      }
    }
  std::sort(faces.begin(), faces.end(), [](const Face& x, const Face& y) {
    return x.owner != y.owner ? x.owner < y.owner : x.neighbour != y.neighbour ? x.neighbour < y.neighbour : x.from < y.from;
  });
  const Index ninternal = Index(faces.size());

  // Boundary faces, patch by patch in the order of m.patches.
  std::map<std::int32_t, std::vector<std::size_t>> by_tag;
  for (std::size_t i = 0; i < m.boundary.size(); ++i) by_tag[m.boundary.tag[i]].push_back(i);
  struct PatchRange {
    std::string name;
    bool wall;
    Index start, count;
  };
  std::vector<PatchRange> patches;
  for (const Patch& p : m.patches) {
    PatchRange r{foam_word(p.name), is_wall(p.name), Index(faces.size()), 0};
    for (std::size_t i : by_tag[p.tag]) {
      faces.push_back({m.boundary.cell[i], -1, pack_cf(m.boundary.cell[i], m.boundary.face[i]), false});
      ++r.count;
    }
    patches.push_back(r);
  }
  const std::string note = "nPoints:" + std::to_string(m.num_nodes()) + " nCells:" + std::to_string(m.num_cells()) +
                           " nFaces:" + std::to_string(faces.size()) + " nInternalFaces:" + std::to_string(ninternal);

  {
    FoamFile f(dir / "points", "vectorField", "points", note);
    f << m.num_nodes() << "\n(\n";
    for (Index n = 0; n < m.num_nodes(); ++n) {
      const double* p = m.point(n);
      f << '(' << p[0] << ' ' << p[1] << ' ' << p[2] << ")\n";
    }
    f << ")\n";
    f.close();
  }
  {
    FoamFile f(dir / "faces", "faceList", "faces", note);
    f << Index(faces.size()) << "\n(\n";
    std::vector<Index> poly;
    for (const Face& face : faces) {
      Index fn[4];
      const int n = face_nodes(m, cf_cell(face.from), cf_face(face.from), fn);
      if (face.reversed) std::reverse(fn, fn + n);
      poly.clear();
      for (int k = 0; k < n; ++k) {
        poly.push_back(fn[k]);
        split_edge_nodes(mids, fn[k], fn[(k + 1) % n], poly);
      }
      f << Index(poly.size()) << '(';
      for (std::size_t k = 0; k < poly.size(); ++k) f << (k ? " " : "") << poly[k];
      f << ")\n";
    }
    f << ")\n";
    f.close();
  }
  {
    FoamFile f(dir / "owner", "labelList", "owner", note);
    f << Index(faces.size()) << "\n(\n";
    for (const Face& face : faces) f << face.owner << '\n';
    f << ")\n";
    f.close();
  }
  {
    FoamFile f(dir / "neighbour", "labelList", "neighbour", note);
    f << ninternal << "\n(\n";
    for (Index i = 0; i < ninternal; ++i) f << faces[i].neighbour << '\n';
    f << ")\n";
    f.close();
  }
  {
    FoamFile f(dir / "boundary", "polyBoundaryMesh", "boundary");
    f << Index(patches.size()) << "\n(\n";
    for (const PatchRange& p : patches) {
      f << "    " << p.name << "\n    {\n        type            " << (p.wall ? "wall" : "patch") << ";\n";
      if (p.wall) f << "        inGroups        List<word> 1(wall);\n";
      f << "        nFaces          " << p.count << ";\n        startFace       " << p.start << ";\n    }\n";
    }
    f << ")\n";
    f.close();
  }
  {
    // One zone per body: the cells whose centre lies inside it (the first
    // body containing it, when bodies overlap).
    FoamFile f(dir / "cellZones", "regIOobject", "cellZones");
    const std::size_t nzones = mask ? body_names.size() : 0;
    f << Index(nzones) << "\n(\n";
    for (std::size_t b = 0; b < nzones; ++b) {
      std::vector<Index> cells;
      for (Index c = 0; c < m.num_cells(); ++c)
        if (mask->cell_body[c] == std::int32_t(b)) cells.push_back(c);
      f << foam_word(body_names[b]) << "\n{\n    type cellZone;\n    cellLabels List<label> " << Index(cells.size())
        << "\n(\n";
      for (Index c : cells) f << c << '\n';
      f << ")\n;\n}\n";
    }
    f << ")\n";
    f.close();
  }
}

}  // namespace

void write_polymesh(const std::string& path, const Mesh& m, const Interfaces& ifs, const Midpoints& mids,
                    const NativeMeta&, const Mask* mask, const std::vector<std::string>& body_names) {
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
    write_files(temp, m, ifs, mids, mask, body_names);
    for (const auto& e : fs::directory_iterator(temp)) {
      const int fd = open(e.path().c_str(), O_RDONLY);
      if (fd < 0 || fsync(fd) != 0) {
        if (fd >= 0) close(fd);
        throw OutputError(path, "cannot flush " + e.path().string());
      }
      close(fd);
    }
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
