#pragma once
// Shared by the libFuzzer targets: the readers under test take file paths, so
// each input is written to a per-process temporary file with the extension the
// reader expects, and read back expecting only the reader's own error.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

namespace impulse::fuzzing {

inline std::filesystem::path write_input(const uint8_t* data, size_t size, const std::string& extension) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("impulse-fuzz-" + std::to_string(getpid()) + extension);
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(data), std::streamsize(size));
  return path;
}

/// Runs `read` on the input written to a file: it must return or throw `Error`
/// (the reader's own clean error); anything else propagates to libFuzzer,
/// which reports it as a finding.
template <typename Error, typename Read>
int read_expecting(const uint8_t* data, size_t size, const std::string& extension, Read read) {
  const auto path = write_input(data, size, extension);
  try {
    read(path);
  } catch (const Error&) {
  }
  return 0;
}

}  // namespace impulse::fuzzing
