add_library(impulse_neural
  contact_impulse_spread.cpp
  features.cpp
  graph_network.cpp
  mesh_graph.cpp
  mesh_graph_net_stepper.cpp
  mlp.cpp
  stage_times.cpp
  momentum_gnn_stepper.cpp
  network_weights.cpp
  neural_stepper.cpp
  velocity_projection.cpp
)
add_library(impulse::neural ALIAS impulse_neural)
target_include_directories(impulse_neural PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse_neural PUBLIC impulse::sim nlohmann_json::nlohmann_json PRIVATE ${BLAS_LIBRARIES})
# Float32 products go to the system BLAS's sgemm (OpenBLAS, with run-time CPU
# dispatch: about 4x Eigen's portable SSE kernels here, docs/performance.md).
