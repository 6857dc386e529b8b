add_library(impulse_neural
  contact_compliance.cpp
  contact_impulse_spread.cpp
  features.cpp
  graph_network.cpp
  impulse_assembly.cpp
  mesh_graph.cpp
  matrix_product.cpp
  mesh_graph_net_stepper.cpp
  mlp.cpp
  stage_times.cpp
  momentum_gnn_stepper.cpp
  network_weights.cpp
  network_line_search.cpp
  neural_stepper.cpp
  rest_input_test.cpp
  velocity_projection.cpp
)
add_library(impulse::neural ALIAS impulse_neural)
target_include_directories(impulse_neural PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_neural PUBLIC impulse::sim nlohmann_json::nlohmann_json PRIVATE ${BLAS_LIBRARIES}
                      PkgConfig::LIBXSMM)
# Float32 products go to libxsmm's JIT kernels, shapes libxsmm does not generate to the
# system BLAS's sgemm (OpenBLAS, run-time CPU dispatch); neural/matrix_product.hpp.
