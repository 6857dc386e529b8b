#include "mesh/tet_mesh_io.hpp"

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <unordered_map>

#include "mesh/packed_arrays.hpp"
#include "io/input_file.hpp"
#include "io/guarded_read.hpp"

namespace impulse {
namespace {

/// MSH files order a tet's nodes positively (Gmsh's convention); a mesh whose
/// tets are all negative uses the other convention and is flipped whole. A
/// mesh with both is broken: its negative tets are inverted elements.
/// Zero-volume tets are left for the model builder, which names them.
void orient_consistently(const std::string& name, const std::vector<std::size_t>& tags,
                         const std::vector<double>& volume6, TetList* tets) {
  const auto negative = std::count_if(volume6.begin(), volume6.end(), [](double v) { return v < 0.0; });
  const auto positive = std::count_if(volume6.begin(), volume6.end(), [](double v) { return v > 0.0; });
  if (negative > 0 && positive > 0) {
    const auto first = std::find_if(volume6.begin(), volume6.end(), [](double v) { return v < 0.0; }) - volume6.begin();
    throw MeshError(name + ": element " + std::to_string(tags[first]) + " is inverted (" + std::to_string(negative) +
                    " of " + std::to_string(volume6.size()) + " tets are oriented against the rest of the mesh)");
  }
  if (negative > 0)
    for (int t = 0; t < tets->rows(); ++t) std::swap((*tets)(t, 2), (*tets)(t, 3));
}

}  // namespace

TetMesh read_msh_tet_mesh(const std::filesystem::path& path) {
  const std::string name = path.string();
  if (const std::string why = input_file_problem(path, "no such mesh file"); !why.empty())
    throw MeshError(name + ": " + why);
  std::vector<std::size_t> node_tags, tet_tags, tet_nodes;
  std::vector<double> coords;
  // Gmsh crashes on some malformed files; it reads in a fresh process.
  std::string packed;
  try {
    packed = read_in_fresh_process("msh", path);
  } catch (const FileReaderCrashed& e) {
    throw MeshError(name + ": Gmsh " + e.what() + " reading the file; it is not a valid MSH file");
  } catch (const std::runtime_error& e) {  // Gmsh's own error, or no reader program
    throw MeshError(name + ": " + e.what());
  }
  size_t at = 0;
  unpack(packed, &at, &node_tags);
  unpack(packed, &at, &coords);
  unpack(packed, &at, &tet_tags);
  unpack(packed, &at, &tet_nodes);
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
  std::vector<double> volume6(tet_tags.size());
  for (std::size_t t = 0; t < tet_tags.size(); ++t) {
    for (int c = 0; c < 4; ++c) mesh.tets(t, c) = index_of_tag[tet_nodes[4 * t + c]];
    Mat3 D;
    for (int k = 0; k < 3; ++k)
      D.col(k) = (mesh.vertices.row(mesh.tets(t, k + 1)) - mesh.vertices.row(mesh.tets(t, 0)))
                     .transpose();
    volume6[t] = D.determinant();
  }
  orient_consistently(name, tet_tags, volume6, &mesh.tets);
  return mesh;
}

}  // namespace impulse
