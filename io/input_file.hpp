#pragma once
// Whether a path can be read as an input file, checked before anything opens
// it: opening a FIFO blocks until a writer comes, and reading /dev/zero never
// ends, so those must be refused by what they are, not by what reading them does.
#include <filesystem>
#include <string>

namespace impulse {

/// "" when `path` is a regular file (or a link to one); otherwise why it is not,
/// for a message "<path>: <why>": `missing` when nothing is there (each reader
/// says what it looked for, e.g. "no such weights file"), "is a directory, not a
/// file", or "is not a regular file (a device, a FIFO or a socket)".
std::string input_file_problem(const std::filesystem::path& path, const std::string& missing);

}  // namespace impulse
