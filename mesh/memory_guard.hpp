#pragma once
// Refusing work that cannot fit in memory before allocating it (issue 10,
// docs/robustness.md): meshes requested at a resolution or vertex count whose
// estimated footprint exceeds the memory available are errors that give the
// estimate.
#include <string>

namespace impulse {

/// Peak bytes per mesh vertex of building a scene, measured: a 0.3 m box at
/// resolution 0.01 m (22,983 vertices, 123,262 tets) peaks at 160 MB resident
/// in `impulse validate` (`/usr/bin/time -v`), about 100 MB above the program's
/// baseline, i.e. 4.4 KB per vertex; doubled for the solver's first factorization.
inline constexpr double kBytesPerMeshVertex = 8192.0;

/// Mesh volume (3D) or area (2D) per vertex in units of h^dim for Gmsh meshes
/// with target edge length h, measured on boxes and sheets (mesh/mesh_generation.cpp).
inline constexpr double kVolumePerVertex = 1.2, kAreaPerVertex = 0.43;

/// MemAvailable from /proc/meminfo (bytes), or the physical memory if that is unreadable.
double available_memory_bytes();

/// Throws MeshError "`what` would need about X GiB (N vertices), more than the
/// Y GiB available" when `vertices` * kBytesPerMeshVertex exceeds the memory available.
void require_mesh_memory(double vertices, const std::string& what);

}  // namespace impulse
