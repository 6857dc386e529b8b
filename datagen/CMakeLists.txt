# Dataset generation: configs (scenes/datasets/*.json) and the reference rollouts.
add_library(impulse_datagen
  dataset_config.cpp
  dataset_generator.cpp
  rest_mesh_jitter.cpp
)
add_library(impulse::datagen ALIAS impulse_datagen)
target_include_directories(impulse_datagen PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_datagen PUBLIC impulse::io impulse::scene_format impulse::mesh impulse::sim impulse::contact)
