// The assimp side of mesh/surface_mesh_io.hpp (mesh/meshing.hpp), run in the
// mesher module.
#include "mesh/meshing.hpp"
#include "io/input_file.hpp"

#include <map>

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <assimp/Importer.hpp>

namespace impulse::meshing {

TriMesh read_surface_mesh(const std::filesystem::path& path) {
  const std::string name = path.string();
  if (const std::string why = input_file_problem(path, "no such mesh file"); !why.empty())
    throw MeshError(name + ": " + why);
  Assimp::Importer importer;
  const aiScene* scene = importer.ReadFile(
      name, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices | aiProcess_PreTransformVertices);
  if (!scene || !scene->mRootNode)
    throw MeshError(name + ": assimp could not read the surface (" + importer.GetErrorString() + ")");

  std::map<std::array<double, 3>, int> welded;
  std::vector<std::array<double, 3>> vertices;
  std::vector<std::array<int, 3>> triangles;
  for (unsigned m = 0; m < scene->mNumMeshes; ++m) {
    const aiMesh* mesh = scene->mMeshes[m];
    std::vector<int> index(mesh->mNumVertices);
    for (unsigned v = 0; v < mesh->mNumVertices; ++v) {
      const aiVector3D& p = mesh->mVertices[v];
      const std::array<double, 3> key{p.x, p.y, p.z};
      if (!std::isfinite(key[0]) || !std::isfinite(key[1]) || !std::isfinite(key[2]))
        throw MeshError(name + ": vertex " + std::to_string(v) + " of mesh " + std::to_string(m) +
                        " has a non-finite coordinate");
      const auto [it, inserted] = welded.emplace(key, static_cast<int>(vertices.size()));
      if (inserted) vertices.push_back(key);
      index[v] = it->second;
    }
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      const std::array<int, 3> t{index[face.mIndices[0]], index[face.mIndices[1]],
                                 index[face.mIndices[2]]};
      if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) continue;
      triangles.push_back(t);
    }
  }
  if (triangles.empty()) throw MeshError(name + ": the file has no triangles");
  TriMesh out;
  out.vertices.resize(vertices.size(), 3);
  for (size_t i = 0; i < vertices.size(); ++i)
    out.vertices.row(i) << vertices[i][0], vertices[i][1], vertices[i][2];
  out.triangles.resize(triangles.size(), 3);
  for (size_t t = 0; t < triangles.size(); ++t)
    out.triangles.row(t) << triangles[t][0], triangles[t][1], triangles[t][2];
  return out;
}

}  // namespace impulse::meshing
