#include "io/input_file.hpp"

namespace impulse {

std::string input_file_problem(const std::filesystem::path& path, const std::string& missing) {
  std::error_code ec;
  const std::filesystem::file_status s = std::filesystem::status(path, ec);  // follows links
  switch (s.type()) {
    case std::filesystem::file_type::regular:
      return "";
    case std::filesystem::file_type::directory:
      return "is a directory, not a file";
    case std::filesystem::file_type::not_found:
    case std::filesystem::file_type::none:
      return missing;
    default:  // block or character device, FIFO, socket, or unknown
      return "is not a regular file (a device, a FIFO or a socket)";
  }
}

}  // namespace impulse
