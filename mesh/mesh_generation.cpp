// mesh/mesh_generation.hpp through the mesher module (mesh/mesher_module.hpp).
#include "mesh/mesh_generation.hpp"

#include "mesh/mesher_module.hpp"

namespace impulse {

TetMesh generate_tet_primitive(const PrimitiveSpec& spec) {
  return mesher_module().generate_tet_primitive(spec);
}

TriMesh generate_surface_primitive(const PrimitiveSpec& spec) {
  return mesher_module().generate_surface_primitive(spec);
}

TetMesh tetrahedralize_surface(const TriMesh& surface, double tet_size, const std::string& label) {
  return mesher_module().tetrahedralize_surface(surface, tet_size, label);
}

}  // namespace impulse
