add_executable(impulse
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

# impulse-file-reader: reads one untrusted file in a process of its own for the
# guarded readers (io/guarded_read.hpp); found beside the running program, or
# as io/install_layout.hpp says. Every target that reads files depends on it.
add_executable(impulse-file-reader file_reader_main.cpp)
target_include_directories(impulse-file-reader PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(impulse-file-reader PRIVATE impulse::mesh impulse::io)
add_dependencies(impulse impulse-file-reader)
