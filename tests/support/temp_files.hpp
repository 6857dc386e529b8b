#pragma once
// Temporary directories and files for tests.
#include <filesystem>
#include <string>

namespace impulse::testing {

/// A fresh, empty directory under the test temp dir, named after the current test.
std::filesystem::path fresh_directory(const std::string& tag = "");
/// Writes `text` to `path` (creating parent directories) and returns the path.
std::filesystem::path write_file(const std::filesystem::path& path, const std::string& text);
std::string read_text(const std::filesystem::path& path);

}  // namespace impulse::testing
