add_executable(impulse
  child_process.cpp
  compare_command.cpp
  dataset_command.cpp
  info_command.cpp
  main.cpp
  progress.cpp
  recover_command.cpp
  run_command.cpp
  validate_command.cpp
  weights_command.cpp
)
target_include_directories(impulse PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse PRIVATE impulse::eval impulse::datagen impulse::scenes impulse::io impulse::sim CLI11::CLI11)
# IMPULSE_VERSION: the project() version, the one place it is written.
target_compile_definitions(impulse PRIVATE IMPULSE_VERSION="impulse ${PROJECT_VERSION}"
                                          IMPULSE_PYTHON="/usr/bin/python3")
