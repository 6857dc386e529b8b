# File formats and their record types: scene JSON reading, trajectories, datasets,
# weights (HDF5), XDMF and frame export, guarded reads and child processes, the
# install layout. The
# readers must not link Gmsh or assimp (checked by cmake/LinkRule.cmake), so that
# a program that only reads impulse's files does not carry the mesher.
add_library(impulse_io
  child_process.cpp
  dataset_file.cpp
  frame_export.cpp
  guarded_read.cpp
  hdf5_util.cpp
  input_file.cpp
  install_layout.cpp
  json_reader.cpp
  module_loader.cpp
  output_error.cpp
  shipped_checksums.cpp
  trajectory_file.cpp
  trajectory_recovery.cpp
  weights_file.cpp
  xdmf_writer.cpp
)
add_library(impulse::io ALIAS impulse_io)
target_include_directories(impulse_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_io PUBLIC impulse::sim impulse::neural nlohmann_json::nlohmann_json PRIVATE impulse_hdf5 PkgConfig::NETTLE ${CMAKE_DL_LIBS})
target_compile_definitions(impulse_io PRIVATE IMPULSE_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             IMPULSE_BINARY_DIR="${PROJECT_BINARY_DIR}")
