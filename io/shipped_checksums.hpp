#pragma once
// Files the project ships, known by their bytes. A directory's SHA256SUMS (the
// format of coreutils' sha256sum: per line 64 hex digits, two spaces and a
// file name) lists the SHA-256 of files whose bytes were read cleanly when
// they were made, as assets/weights/SHA256SUMS does for the shipped networks.
// A file whose SHA-256 now equals its entry there is the same bytes, which
// HDF5 reads without fault, so the guarded readers (io/guarded_read.hpp) read
// it in this process without first reading it in a fresh one (that check
// costs 30-40 ms a file: a process start that loads HDF5). Any other file, a
// changed one included, keeps the check.
#include <filesystem>
#include <string>

namespace impulse {

/// SHA-256 of the file's bytes, 64 lowercase hex digits; empty if it cannot be read.
std::string sha256_of_file(const std::filesystem::path& path);

/// Whether the SHA256SUMS beside `path` lists its file name with the SHA-256
/// its bytes have now.
bool matches_shipped_checksum(const std::filesystem::path& path);

}  // namespace impulse
