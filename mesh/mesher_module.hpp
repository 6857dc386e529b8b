#pragma once
// The mesher module: the Gmsh and assimp code (mesh/meshing.hpp) in a shared
// object of its own, impulse_mesher.so, that a process loads (dlopen) the first
// time it asks for a mesh: a primitive, a tetrahedralized surface or a surface
// file. Until then nothing of Gmsh is loaded. The module is found as
// io/install_layout.hpp says (mesher_module_file).
//
// The module and its callers are built together from one tree, with one
// compiler and one libstdc++, so the table below passes C++ types; a module
// from another build is refused by its version and size.
#include <filesystem>
#include <string>

#include "mesh/primitive_spec.hpp"
#include "mesh/tet_mesh_io.hpp"

namespace impulse {

/// What the module offers: mesh/meshing.hpp's functions.
struct MesherApi {
  int version;      ///< kMesherApiVersion of the build that made the module
  int struct_size;  ///< sizeof(MesherApi) there
  TetMesh (*generate_tet_primitive)(const PrimitiveSpec&);
  TriMesh (*generate_surface_primitive)(const PrimitiveSpec&);
  TetMesh (*tetrahedralize_surface)(const TriMesh&, double, const std::string&);
  TriMesh (*read_surface_mesh)(const std::filesystem::path&);
};

/// Raised when this table changes.
inline constexpr int kMesherApiVersion = 1;

/// The module's entry point: `extern "C" const MesherApi* impulse_mesher_api()`.
inline constexpr const char* kMesherEntryPoint = "impulse_mesher_api";

/// The loaded module's table, loading it on the first call (thread-safe).
/// Throws MeshError saying where the module was looked for, or why it could
/// not be loaded.
const MesherApi& mesher_module();

/// Whether this process has loaded the module (for the tests).
bool mesher_module_loaded();

}  // namespace impulse
