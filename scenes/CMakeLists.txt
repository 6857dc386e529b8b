# The scene format: parsing and validation, building a Model with its colliders,
# the stepper factory and settings, and the recorder that writes a run's frames.
add_library(impulse_scenes
  collider_builder.cpp
  recorder.cpp
  scene_builder.cpp
  scene_parser.cpp
  stepper_factory.cpp
  stepper_settings.cpp
)
add_library(impulse::scenes ALIAS impulse_scenes)
target_include_directories(impulse_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_scenes PUBLIC impulse::io impulse::mesh impulse::sim impulse::contact impulse::neural nlohmann_json::nlohmann_json)
