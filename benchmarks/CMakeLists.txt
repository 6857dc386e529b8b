add_executable(ie_armadillo ie_armadillo.cpp)
target_link_libraries(ie_armadillo PRIVATE impulse::sim impulse::scenes)
target_compile_definitions(ie_armadillo PRIVATE
  IMPULSE_SHARED_ASSETS_DIR="${IMPULSE_SHARED_ASSETS}")

add_executable(neural_steppers neural_steppers.cpp)
target_link_libraries(neural_steppers PRIVATE impulse::neural impulse::scenes ${BLAS_LIBRARIES})
target_compile_definitions(neural_steppers PRIVATE
  IMPULSE_SHARED_ASSETS_DIR="${IMPULSE_SHARED_ASSETS}")
