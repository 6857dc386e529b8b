// mesh/surface_mesh_io.hpp through the mesher module (mesh/mesher_module.hpp).
#include "mesh/surface_mesh_io.hpp"

#include "mesh/mesher_module.hpp"

namespace impulse {

TriMesh read_surface_mesh(const std::filesystem::path& path) { return mesher_module().read_surface_mesh(path); }

}  // namespace impulse
