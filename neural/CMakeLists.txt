add_library(impulse_neural
  bf16.cpp
  contact_compliance.cpp
  contact_impulse_spread.cpp
  features.cpp
  gelu.cpp
  graph_network.cpp
  hinge_batch.cpp
  impulse_assembly.cpp
  mesh_graph.cpp
  matrix_product.cpp
  mesh_graph_net_stepper.cpp
  message_blocks.cpp
  mlp.cpp
  stage_times.cpp
  momentum_gnn_stepper.cpp
  network_weights.cpp
  network_line_search.cpp
  neural_stepper.cpp
  rest_input_test.cpp
  velocity_projection.cpp
  vertex_order.cpp
)
add_library(impulse::neural ALIAS impulse_neural)
target_include_directories(impulse_neural PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_neural PUBLIC impulse::sim nlohmann_json::nlohmann_json PRIVATE ${BLAS_LIBRARIES}
                      PkgConfig::LIBXSMM mvec Boost::headers)
# The hinge batches' square roots vectorize only without errno (their
# arguments are squared norms); libmvec gives the vector atan2.
set_source_files_properties(hinge_batch.cpp PROPERTIES COMPILE_OPTIONS -fno-math-errno)
# Float32 products go to libxsmm's JIT kernels, shapes libxsmm does not generate to the
# system BLAS's sgemm (OpenBLAS, run-time CPU dispatch); neural/matrix_product.hpp.
