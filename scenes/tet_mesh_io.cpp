#include "scenes/tet_mesh_io.hpp"

#include <unordered_map>

#include <gmsh.h>

#include "scenes/gmsh_session.hpp"

namespace impulse {

TetMesh read_msh_tet_mesh(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec))
    throw MeshError(name + ": no such mesh file");
  GmshSession session;
  std::vector<std::size_t> node_tags, tet_tags, tet_nodes;
  std::vector<double> coords, params;
  try {
    gmsh::open(name);
    gmsh::model::mesh::getNodes(node_tags, coords, params, -1, -1, false, false);
    gmsh::model::mesh::getElementsByType(4, tet_tags, tet_nodes);
  } catch (const std::exception& e) {
    throw MeshError(name + ": Gmsh could not read the mesh (" + e.what() + ")");
  } catch (...) {
    throw MeshError(name + ": Gmsh could not read the mesh");
  }
  if (tet_tags.empty()) throw MeshError(name + ": the mesh has no tetrahedra");

  std::unordered_map<std::size_t, int> index_of_tag;
  for (std::size_t tag : tet_nodes) index_of_tag.emplace(tag, -1);
  std::unordered_map<std::size_t, std::size_t> coord_of_tag;
  for (std::size_t k = 0; k < node_tags.size(); ++k) coord_of_tag[node_tags[k]] = k;

  std::vector<std::size_t> used;
  for (auto& [tag, idx] : index_of_tag) used.push_back(tag);
  std::sort(used.begin(), used.end());
  TetMesh mesh;
  mesh.vertices.resize(used.size(), 3);
  for (std::size_t k = 0; k < used.size(); ++k) {
    const auto it = coord_of_tag.find(used[k]);
    if (it == coord_of_tag.end())
      throw MeshError(name + ": tetrahedra refer to node " + std::to_string(used[k]) +
                      ", which the file does not define");
    index_of_tag[used[k]] = static_cast<int>(k);
    for (int c = 0; c < 3; ++c) mesh.vertices(k, c) = coords[3 * it->second + c];
  }
  mesh.tets.resize(tet_tags.size(), 4);
  for (std::size_t t = 0; t < tet_tags.size(); ++t) {
    for (int c = 0; c < 4; ++c) mesh.tets(t, c) = index_of_tag[tet_nodes[4 * t + c]];
    Mat3 D;
    for (int k = 0; k < 3; ++k)
      D.col(k) = (mesh.vertices.row(mesh.tets(t, k + 1)) - mesh.vertices.row(mesh.tets(t, 0)))
                     .transpose();
    if (D.determinant() < 0.0) std::swap(mesh.tets(t, 2), mesh.tets(t, 3));
  }
  return mesh;
}

}  // namespace impulse
