add_executable(ie_armadillo ie_armadillo.cpp)
target_link_libraries(ie_armadillo PRIVATE impulse::sim impulse::scenes CLI11::CLI11)
target_compile_definitions(ie_armadillo PRIVATE
  IMPULSE_MESHES_DIR="${IMPULSE_ASSETS}/meshes")

add_executable(neural_steppers neural_steppers.cpp)
target_link_libraries(neural_steppers PRIVATE impulse::neural impulse::scenes CLI11::CLI11 ${BLAS_LIBRARIES})
target_compile_definitions(neural_steppers PRIVATE
  IMPULSE_MESHES_DIR="${IMPULSE_ASSETS}/meshes")
