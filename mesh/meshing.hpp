#pragma once
// The implementations behind mesh/mesh_generation.hpp and mesh/surface_mesh_io.hpp,
// the code that links Gmsh and assimp. They are compiled into the mesher module
// (impulse_mesher.so, loaded on the first mesh a process asks for:
// mesh/mesher_module.hpp) and into the mesh reader program; the impulse program,
// its libraries and the Python extension link none of them, so that a process
// that meshes nothing does not load Gmsh's ~140 libraries (0.2 s of start-up,
// all of them bound at load; docs/performance.md, "The mesher as a module").
#include <filesystem>
#include <string>

#include "mesh/mesh_generation.hpp"
#include "mesh/surface_mesh_io.hpp"

namespace impulse::meshing {

TetMesh generate_tet_primitive(const PrimitiveSpec& spec);
TriMesh generate_surface_primitive(const PrimitiveSpec& spec);
TetMesh tetrahedralize_surface(const TriMesh& surface, double tet_size, const std::string& label);
TriMesh read_surface_mesh(const std::filesystem::path& path);

/// Gmsh's view of an MSH file, read in this process (for the mesh reader
/// program, io/guarded_read.hpp): node tags, coordinates, tet tags and tet
/// nodes, each as a 64-bit count and the raw values (mesh/packed_arrays.hpp).
/// Throws std::runtime_error with Gmsh's reason.
std::string read_msh_packed_in_process(const std::string& name);

}  // namespace impulse::meshing
