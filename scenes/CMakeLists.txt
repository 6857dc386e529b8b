add_library(impulse_scenes
  collider_builder.cpp
  comparison.cpp
  converged_reference.cpp
  dataset_config.cpp
  dataset_file.cpp
  dataset_generator.cpp
  frame_export.cpp
  gmsh_session.cpp
  hdf5_util.cpp
  input_file.cpp
  install_layout.cpp
  json_reader.cpp
  isolated_call.cpp
  memory_guard.cpp
  output_error.cpp
  pareto.cpp
  mesh_generation.cpp
  recorder.cpp
  scene_builder.cpp
  scene_parser.cpp
  step_problem.cpp
  stepper_factory.cpp
  stepper_settings.cpp
  surface_mesh_io.cpp
  tet_mesh_io.cpp
  weights_file.cpp
  trajectory_file.cpp
  trajectory_recovery.cpp
  xdmf_writer.cpp
)
add_library(impulse::scenes ALIAS impulse_scenes)
target_include_directories(impulse_scenes PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_scenes PUBLIC impulse::sim impulse::contact impulse::neural nlohmann_json::nlohmann_json PRIVATE impulse_gmsh assimp::assimp hdf5::hdf5)
target_compile_definitions(impulse_scenes PRIVATE IMPULSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
