// orient_consistently for triangle surfaces (mesh/mesh_generation.hpp): topology
// only, no Gmsh, so both the mesher module and its callers have it.
#include <stdexcept>

#include "mesh/mesh_generation.hpp"
#include "sim/mesh_topology.hpp"

namespace impulse {

void orient_consistently(TriMesh* mesh, const std::string& label) {
  try {
    impulse::orient_consistently(mesh->vertices, &mesh->triangles);
  } catch (const std::invalid_argument& e) {
    throw MeshError(label + ": " + e.what());
  }
}

}  // namespace impulse
