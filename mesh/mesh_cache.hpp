#pragma once
// Generated primitive meshes, and tet meshes read from MSH files, kept on
// disk, so that a scene meshed or read once is read back on its next run
// without loading the mesher module or starting the MSH reader program, and
// so Gmsh (0.2 s of start-up, docs/performance.md, "A mesh cache").
//
// Where: $IMPULSE_MESH_CACHE (a directory; "off" turns the cache off), else
// $XDG_CACHE_HOME/impulse/meshes, else $HOME/.cache/impulse/meshes. Deleting
// the directory is always safe.
//
// An entry is named by a 64-bit FNV-1a hash of its key and holds the key itself,
// so that a hash collision is a miss, not a wrong mesh. The key is the request
// (what is meshed and every field of its PrimitiveSpec, to the last bit) and
// the mesher's identity: the module file's path, size and modification time,
// and the same of the Gmsh library it was built against, so that a rebuilt
// module or an upgraded Gmsh meshes anew. An entry is written to a temporary
// file and renamed into place (readers see a whole entry or none), and ends
// with a checksum of its data; a truncated or corrupt entry is a miss and is
// written again. A cache that cannot be written (a read-only disk, a path that
// is a file) costs a warning, once, and meshing each run; it never fails one.
#include <filesystem>

#include "mesh/primitive_spec.hpp"
#include "mesh/tet_mesh_io.hpp"

namespace impulse {

/// The cache directory as above; empty when the cache is off or no home is known.
std::filesystem::path mesh_cache_dir();

/// generate_tet_primitive and generate_surface_primitive (mesh/mesh_generation.hpp)
/// through the cache.
TetMesh cached_tet_primitive(const PrimitiveSpec& spec);
TriMesh cached_surface_primitive(const PrimitiveSpec& spec);

/// read_msh_tet_mesh (mesh/tet_mesh_io.hpp) through the cache: an MSH file
/// read once (by the reader process, io/guarded_read.hpp) is read back from
/// its entry until the file, the reader program or Gmsh changes (path, size,
/// modification time). A file that does not read is not stored: its error
/// comes every time. Without it every run of the Armadillo started a reader
/// process that loads Gmsh (docs/performance.md, "The Armadillo's mesh from
/// the cache").
TetMesh cached_msh_tet_mesh(const std::filesystem::path& path);

}  // namespace impulse
