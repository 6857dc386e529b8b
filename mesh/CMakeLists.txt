# Meshes: generated primitives and tetrahedralized surfaces (Gmsh), reading .msh
# (Gmsh) and triangle surfaces (assimp), the meshing memory guard.
add_library(impulse_mesh
  gmsh_session.cpp
  memory_guard.cpp
  mesh_generation.cpp
  surface_mesh_io.cpp
  tet_mesh_io.cpp
)
add_library(impulse::mesh ALIAS impulse_mesh)
target_include_directories(impulse_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_mesh PUBLIC impulse::io impulse::sim PRIVATE impulse_gmsh assimp::assimp)
