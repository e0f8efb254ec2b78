// Background mesh input through the Gmsh SDK: it reads MSH 2.2 and 4.1,
// ASCII and binary, and meshes .geo files, so immerse parses no MSH itself.
// Part of the Gmsh module (gmsh_module.hpp); read_gmsh() checks the result.
#include <gmsh.h>

#include <unordered_map>

#include "core/error.hpp"
#include "io/gmsh_module.hpp"
#include "io/gmsh_session.hpp"

namespace immerse {
namespace {

std::string type_name(int gmsh_type) {
  std::string name;
  int dim = 0, order = 0, nn = 0, np = 0;
  std::vector<double> coord;
  try {
    gmsh::model::mesh::getElementProperties(gmsh_type, name, dim, order, nn, coord, np);
  } catch (...) {
    return "type " + std::to_string(gmsh_type);
  }
  return name + " (Gmsh type " + std::to_string(gmsh_type) + ")";
}

// Keeps only the nodes that volume cells use (Gmsh files also hold nodes of
// geometry points and curves), numbered in their original order.
void compact_nodes(Mesh& m, RawBoundary& raw) {
  std::vector<Index> map(m.num_nodes(), -1);
  for (Index n : m.nodes) map[n] = 0;
  Index next = 0;
  for (Index& v : map)
    if (v == 0) v = next++;
  FillLater<double> xyz(3 * next);
  for (Index n = 0; n < Index(map.size()); ++n)
    if (map[n] >= 0)
      for (int d = 0; d < 3; ++d) xyz[3 * map[n] + d] = m.xyz[3 * n + d];
  m.xyz = std::move(xyz);
  for (NodeId& n : m.nodes) n = NodeId(map[n]);
  // A boundary node no cell uses becomes an id no face has (reported later).
  for (Index& n : raw.nodes)
    if (n >= 0) n = map[n] >= 0 ? map[n] : -2 - n;
}

}  // namespace

void read_gmsh_raw(const std::string& path, Mesh& m, RawBoundary& raw) {
  const bool geo = path.size() >= 4 && path.compare(path.size() - 4, 4, ".geo") == 0;
  GmshSession session;
  try {
    gmsh::open(path);
  } catch (...) {
  }
  if (std::string err = GmshSession::last_error(); !err.empty()) throw InputError(path, err);
  if (geo) {
    try {
      gmsh::model::mesh::generate(3);
    } catch (...) {
    }
    if (std::string err = GmshSession::last_error(); !err.empty())
      throw InputError(path, "meshing failed: " + err);
  }

  std::vector<std::size_t> node_tags;
  std::vector<double> coord, param;
  gmsh::model::mesh::getNodes(node_tags, coord, param, -1, -1, false, false);
  if (node_tags.size() > std::size_t(kMaxNodes))
    throw InputError(path, std::to_string(node_tags.size()) + " nodes, more than one partition holds (" +
                               std::to_string(kMaxNodes) + ")");
  m = Mesh();
  m.xyz.assign(coord.begin(), coord.end());
  std::unordered_map<std::size_t, Index> node_index;
  node_index.reserve(node_tags.size());
  for (std::size_t i = 0; i < node_tags.size(); ++i) node_index.emplace(node_tags[i], Index(i));
  for (double v : m.xyz)
    if (!std::isfinite(v)) throw InputError(path, "non-finite node coordinate");
  auto index_of = [&](std::size_t tag) {
    auto it = node_index.find(tag);
    if (it == node_index.end())
      throw InputError(path, "element refers to undefined node " + std::to_string(tag));
    return it->second;
  };

  // Volume elements.
  std::vector<int> types;
  std::vector<std::vector<std::size_t>> etags, enodes;
  gmsh::model::mesh::getElements(types, etags, enodes, 3, -1);
  std::size_t corners = 0;
  for (const auto& e : enodes) corners += e.size();
  if (corners > std::size_t(kMaxConnectivity))
    throw InputError(path, std::to_string(corners) + " cell corners, more than one partition holds (" +
                               std::to_string(kMaxConnectivity) + ")");
  for (std::size_t b = 0; b < types.size(); ++b) {
    CellType t;
    if (!cell_type_from_gmsh(types[b], t))
      throw InputError(path, "element " + std::to_string(etags[b].at(0)) + ": unsupported " +
                                 type_name(types[b]) +
                                 "; only linear TETRA4, HEXA8, PRISM6 and PYRA5 are refined");
    const int nn = shape(t).corners;
    Index v[8];
    for (std::size_t e = 0; e < etags[b].size(); ++e) {
      for (int k = 0; k < nn; ++k) v[k] = index_of(enodes[b][e * nn + k]);
      m.add_cell(t, {v, std::size_t(nn)}, 0, Index(etags[b][e]));
    }
  }

  // Boundary elements: surfaces of 2D physical groups, keeping tag and name.
  raw = RawBoundary();
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups, 2);
  for (const auto& [dim, ptag] : groups) {
    std::string name;
    gmsh::model::getPhysicalName(dim, ptag, name);
    m.patches.push_back({ptag, name.empty() ? "patch" + std::to_string(ptag) : name});
    std::vector<int> entities;
    gmsh::model::getEntitiesForPhysicalGroup(dim, ptag, entities);
    for (int ent : entities) {
      gmsh::model::mesh::getElements(types, etags, enodes, 2, ent);
      for (std::size_t b = 0; b < types.size(); ++b) {
        if (types[b] != 2 && types[b] != 3)
          throw InputError(path, "boundary element " + std::to_string(etags[b].at(0)) +
                                     ": unsupported " + type_name(types[b]) +
                                     "; only TRI3 and QUAD4 boundary faces");
        const int nn = types[b] == 2 ? 3 : 4;
        for (std::size_t e = 0; e < etags[b].size(); ++e) {
          for (int k = 0; k < 4; ++k)
            raw.nodes.push_back(k < nn ? index_of(enodes[b][e * nn + k]) : -1);
          raw.tag.push_back(ptag);
          raw.id.push_back(Index(etags[b][e]));
        }
      }
    }
  }
  compact_nodes(m, raw);
}

}  // namespace immerse
