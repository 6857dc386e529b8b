# Scenes built: a parsed scene (impulse::scene_format) turned into a Model with
# its meshes and colliders, the stepper factory, and the recorder that writes a
# run's frames.
add_library(impulse_scenes
  collider_builder.cpp
  recorder.cpp
  scene_builder.cpp
  stepper_factory.cpp
)
add_library(impulse::scenes ALIAS impulse_scenes)
target_include_directories(impulse_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_scenes PUBLIC impulse::scene_format impulse::io impulse::mesh impulse::sim impulse::constrained impulse::contact impulse::neural nlohmann_json::nlohmann_json)
