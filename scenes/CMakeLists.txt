add_library(impulse_scenes
  gmsh_session.cpp
  tet_mesh_io.cpp
)
add_library(impulse::scenes ALIAS impulse_scenes)
target_include_directories(impulse_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_scenes PUBLIC impulse::sim PRIVATE impulse_gmsh)
