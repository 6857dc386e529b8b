add_executable(impulse
  dataset_command.cpp
  info_command.cpp
  main.cpp
  progress.cpp
  run_command.cpp
  validate_command.cpp
  weights_command.cpp
)
target_include_directories(impulse PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse PRIVATE impulse::scenes impulse::sim CLI11::CLI11)
