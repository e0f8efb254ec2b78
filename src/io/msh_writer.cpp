// Gmsh MSH 4.1 output (`*.msh`), written through the Gmsh SDK, for round
// trips (it reads back as a background mesh) and for viewing in Gmsh.
//
// What the file holds:
//   - nodes: tags 1..N = immerse node i + 1, all on one discrete volume;
//   - volume cells: element tags 1..C = immerse cell c + 1, in one discrete
//     volume entity, physical volume "fluid" (tag = largest patch tag + 1,
//     so no physical tag repeats across dimensions);
//   - boundary faces: TRI3 / QUAD4 elements, tags C+1.. in native boundary
//     order within each patch, node order = the owner's local face (outward);
//     one discrete surface per patch, physical surface = the patch's tag and
//     name. Faces of a patch with tag <= 0 ("unassigned") are not written:
//     MSH has no physical tag 0, and reading the file back puts such faces in
//     "unassigned" (tag 0) again;
//   - $ElementData view "level": the refinement level of each volume cell.
//
// What it cannot hold: hanging nodes. MSH has no notion of a face covered by
// four smaller faces, so a refined mesh with Tri4Tri/Quad4Quad interfaces is
// written as plain cells whose neighbours do not share faces there; Gmsh
// shows it correctly, but immerse (like any solver) rejects it as
// non-conforming when read back. The interface tables, roots and config are
// only in the native and FSDM files. A uniformly refined mesh (no
// interfaces) is conforming and reads back as a new background mesh.
//
// Binary MSH (Mesh.Binary = 1): node coordinates are stored bit for bit,
// files are about a third of ASCII's size, and Gmsh, meshio and immerse's
// reader all read it.
//
// Gmsh needs the .msh extension to pick the format, so the temporary is
// ".NAME.tmp-PID.msh" (AtomicFile with a suffix), renamed onto the target
// once complete and removed on failure or interruption. This file is part of
// the Gmsh module (gmsh_module.hpp); write_msh() holds the AtomicFile.
#include <gmsh.h>

#include <algorithm>
#include <array>
#include <map>

#include "core/error.hpp"
#include "io/gmsh_module.hpp"
#include "io/gmsh_session.hpp"

namespace immerse {
namespace {

constexpr const char* kModelName = "immerse";
// Gmsh element type of a boundary face, indexed by its number of nodes - 3.
constexpr std::array<int, 2> kFaceGmshType{2, 3};  // TRI3, QUAD4


void build_model(const Mesh& m) {
  gmsh::model::add(kModelName);
  const int vol = gmsh::model::addDiscreteEntity(3);

  const Index nn = m.num_nodes();
  std::vector<std::size_t> node_tags(nn);
  for (Index i = 0; i < nn; ++i) node_tags[i] = std::size_t(i + 1);
  gmsh::model::mesh::addNodes(3, vol, node_tags, std::vector<double>(m.xyz.begin(), m.xyz.end()));

  // Volume cells, one block per type.
  std::array<std::vector<std::size_t>, kNumCellTypes> etags, enodes;
  for (Index c = 0; c < m.num_cells(); ++c) {
    const int t = int(m.type[c]);
    etags[t].push_back(std::size_t(c + 1));
    for (Index n : m.cell_nodes(c)) enodes[t].push_back(std::size_t(n + 1));
  }
  for (int t = 0; t < kNumCellTypes; ++t)
    if (!etags[t].empty()) gmsh::model::mesh::addElementsByType(vol, kShapes[t].gmsh_type, etags[t], enodes[t]);

  // Boundary faces, one discrete surface per patch tag, one block per face type.
  std::map<std::int32_t, std::string> names;
  for (const Patch& p : m.patches) names.emplace(p.tag, p.name);
  struct Surface {
    std::array<std::vector<std::size_t>, 2> tags, nodes;
  };
  std::map<std::int32_t, Surface> surfaces;
  for (const Patch& p : m.patches)
    if (p.tag > 0) surfaces[p.tag];
  const Boundary& b = m.boundary;
  std::size_t next = std::size_t(m.num_cells()) + 1;
  Index fn[4];
  for (std::size_t i = 0; i < b.size(); ++i) {
    if (b.tag[i] <= 0) continue;
    const int n = face_nodes(m, b.cell[i], b.face[i], fn);
    Surface& s = surfaces[b.tag[i]];
    s.tags[n - 3].push_back(next++);
    for (int k = 0; k < n; ++k) s.nodes[n - 3].push_back(std::size_t(fn[k] + 1));
  }
  std::int32_t max_tag = 0;
  for (const auto& [tag, s] : surfaces) {
    const int ent = gmsh::model::addDiscreteEntity(2);
    for (int f = 0; f < 2; ++f)
      if (!s.tags[f].empty()) gmsh::model::mesh::addElementsByType(ent, kFaceGmshType[f], s.tags[f], s.nodes[f]);
    gmsh::model::addPhysicalGroup(2, {ent}, tag);
    const auto it = names.find(tag);
    gmsh::model::setPhysicalName(2, tag, it != names.end() ? it->second : "patch" + std::to_string(tag));
    max_tag = std::max(max_tag, tag);
  }
  gmsh::model::addPhysicalGroup(3, {vol}, max_tag + 1);
  gmsh::model::setPhysicalName(3, max_tag + 1, "fluid");
}

int add_level_view(const Mesh& m) {
  const int view = gmsh::view::add("level");
  std::vector<std::size_t> tags(m.num_cells());
  std::vector<double> level(m.num_cells());
  for (Index c = 0; c < m.num_cells(); ++c) {
    tags[c] = std::size_t(c + 1);
    level[c] = double(m.level[c]);
  }
  if (!tags.empty()) gmsh::view::addHomogeneousModelData(view, 0, kModelName, "ElementData", tags, level, 0., 1);
  return view;
}

// Runs one step against the SDK; an error it logged or threw becomes an
// OutputError naming the file and the step.
template <class F>
void gmsh_step(const std::string& path, const char* what, F&& step) {
  std::string err;
  try {
    step();
  } catch (const std::exception& e) {
    err = e.what();
  } catch (...) {
    err = "unknown error";
  }
  if (std::string logged = GmshSession::last_error(); !logged.empty()) err = logged;
  if (!err.empty()) throw OutputError(path, std::string("Gmsh: ") + what + ": " + err);
}

}  // namespace

void write_msh_temp(const std::string& temp_path, const std::string& path, const Mesh& m) {
  GmshSession session;
  gmsh_step(path, "building the model", [&] { build_model(m); });
  int view = -1;
  gmsh_step(path, "adding the level data", [&] { view = add_level_view(m); });
  gmsh_step(path, "writing", [&] {
    gmsh::option::setNumber("Mesh.MshFileVersion", 4.1);
    gmsh::option::setNumber("Mesh.Binary", 1);
    gmsh::option::setNumber("Mesh.SaveAll", 0);
    gmsh::option::setNumber("PostProcessing.SaveMesh", 0);  // the view appends its data only
    gmsh::option::setNumber("PostProcessing.SaveInterpolationMatrices", 0);  // linear cells need none
    gmsh::write(temp_path);
    if (m.num_cells() > 0) gmsh::view::write(view, temp_path, /*append=*/true);
  });
}

}  // namespace immerse
