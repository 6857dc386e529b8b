# Meshes. Two parts (mesh/meshing.hpp):
#
# impulse_mesh: what every program links: the mesh types, reading .msh through
# the mesh reader program (io/guarded_read.hpp), surface orientation, and the
# generation and surface-reading functions, which call the mesher module.
# It links no Gmsh and no assimp (cmake/LinkRule.cmake checks the programs).
add_library(impulse_mesh
  mesh_cache.cpp
  mesh_generation.cpp
  mesher_module.cpp
  surface_mesh_io.cpp
  surface_orientation.cpp
  tet_mesh_io.cpp
)
add_library(impulse::mesh ALIAS impulse_mesh)
target_include_directories(impulse_mesh PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_mesh PUBLIC impulse::io impulse::sim PRIVATE ${CMAKE_DL_LIBS})
# The mesh cache's key names the Gmsh library the module is built against.
target_compile_definitions(impulse_mesh PRIVATE IMPULSE_GMSH_LIBRARY="${GMSH_LIBRARY}")

# impulse_meshing: the Gmsh and assimp code: primitives, tetrahedralization,
# surface files, the meshing memory guard, and Gmsh's .msh reader. Linked into
# the mesher module (impulse_mesher.so, loaded by impulse_mesh on the first
# mesh a process asks for) and the mesh reader program.
# (surface_orientation.cpp is in both: no program links both libraries.)
add_library(impulse_meshing STATIC
  assimp_surface_io.cpp
  gmsh_mesh_generation.cpp
  gmsh_session.cpp
  memory_guard.cpp
  msh_packed_reader.cpp
  surface_orientation.cpp
)
target_include_directories(impulse_meshing PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_meshing PUBLIC impulse::io impulse::sim PRIVATE impulse_gmsh assimp::assimp)

add_library(impulse_mesher MODULE mesher_module_entry.cpp)
target_link_libraries(impulse_mesher PRIVATE impulse_meshing)
set_target_properties(impulse_mesher PROPERTIES PREFIX "" LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# Whatever links impulse_mesh finds the module built (mesh/mesher_module.hpp).
add_dependencies(impulse_mesh impulse_mesher)
