#pragma once
// Per-frame surface export for Blender and other mesh tools: OBJ or ASCII PLY
// of every body's surface (shell triangles, and the boundary faces of tet meshes).
#include <filesystem>

#include "sim/mesh_topology.hpp"  // tet_boundary_faces
#include "sim/model.hpp"

namespace impulse {

/// All surface triangles of the model (global vertex indices).
TriList model_surface(const Model& model);

void write_obj(const std::filesystem::path& path, const Positions& x, const TriList& faces);
void write_ply(const std::filesystem::path& path, const Positions& x, const TriList& faces);

}  // namespace impulse
