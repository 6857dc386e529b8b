add_executable(ie_armadillo ie_armadillo.cpp)
target_link_libraries(ie_armadillo PRIVATE impulse::sim impulse::mesh CLI11::CLI11)
add_dependencies(ie_armadillo impulse-file-reader)  # reads the .msh through it
target_compile_definitions(ie_armadillo PRIVATE
  IMPULSE_MESHES_DIR="${IMPULSE_ASSETS}/meshes")

add_executable(neural_steppers neural_steppers.cpp)
target_link_libraries(neural_steppers PRIVATE impulse::neural impulse::mesh CLI11::CLI11 ${BLAS_LIBRARIES})
add_dependencies(neural_steppers impulse-file-reader)
target_compile_definitions(neural_steppers PRIVATE
  IMPULSE_MESHES_DIR="${IMPULSE_ASSETS}/meshes")

# oneDNN against impulse's own MLP kernels (docs/performance.md, "oneDNN");
# built where Debian's libdnnl-dev is installed (tools/setup.sh installs it).
find_package(dnnl CONFIG QUIET)
if(dnnl_FOUND)
  add_executable(mlp_kernels mlp_kernels.cpp)
  target_link_libraries(mlp_kernels PRIVATE impulse::neural DNNL::dnnl CLI11::CLI11)
else()
  message(STATUS "oneDNN (libdnnl-dev) not found: benchmarks/mlp_kernels is not built")
endif()
