#include "io/install_layout.hpp"

#include <cstdlib>
#include <system_error>

#ifndef IMPULSE_SOURCE_DIR
#define IMPULSE_SOURCE_DIR "."
#endif

namespace impulse {
namespace {

/// <prefix>/share/impulse for a program running as <prefix>/bin/NAME, when it exists.
std::filesystem::path installed_data_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec || exe.parent_path().filename() != "bin") return {};
  const std::filesystem::path data = exe.parent_path().parent_path() / "share" / "impulse";
  return std::filesystem::is_directory(data / "assets", ec) ? data : std::filesystem::path{};
}

}  // namespace

std::filesystem::path impulse_data_dir() {
  if (const char* dir = std::getenv("IMPULSE_DATA_DIR"); dir != nullptr && *dir != '\0') return dir;
  static const std::filesystem::path installed = installed_data_dir();
  return installed.empty() ? std::filesystem::path(IMPULSE_SOURCE_DIR) : installed;
}

std::filesystem::path shipped_weights_dir() { return impulse_data_dir() / "assets" / "weights"; }

std::filesystem::path python_package_dir() { return impulse_data_dir() / "python"; }

}  // namespace impulse
