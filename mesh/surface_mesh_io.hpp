#pragma once
// Reading triangle surfaces through assimp (obj, ply, stl, glTF, off, ... every
// format assimp reads). All meshes of the file are merged; polygons are
// triangulated; vertices at identical positions are welded; degenerate
// triangles are dropped.
#include <filesystem>

#include "mesh/tet_mesh_io.hpp"

namespace impulse {

TriMesh read_surface_mesh(const std::filesystem::path& path);

}  // namespace impulse
