add_library(impulse_scenes
  gmsh_session.cpp
  stepper_factory.cpp
  tet_mesh_io.cpp
)
add_library(impulse::scenes ALIAS impulse_scenes)
target_include_directories(impulse_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_scenes PUBLIC impulse::sim nlohmann_json::nlohmann_json PRIVATE impulse_gmsh)
