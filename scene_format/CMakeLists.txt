# The scene format: reading and validating a scene file into a SceneSpec, the
# stepper options, and compare's --steppers settings. It does not link the
# mesher (Gmsh, assimp) or load any mesh or weights (checked by
# cmake/LinkRule.cmake), so that a program that only checks scenes, and the
# scene parser's fuzz target, do not carry them; impulse::scenes builds models.
add_library(impulse_scene_format
  scene_parser.cpp
  stepper_options.cpp
  stepper_settings.cpp
  initial_deformation.cpp
)
add_library(impulse::scene_format ALIAS impulse_scene_format)
target_include_directories(impulse_scene_format PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_scene_format PUBLIC impulse::io impulse::sim impulse::neural nlohmann_json::nlohmann_json)
