#pragma once
// Reading untrusted files without letting a crashing third-party reader take
// impulse down. Found by fuzzing (docs/robustness.md): Gmsh 4.8 dereferences a
// null pointer in GModel::_readMSH2 on an MSH 2.2 file with duplicate element
// tags, and Debian's HDF5 1.10.8 reads freed memory decoding a corrupt
// attribute message.
//
// The file is first read by a fresh process, `impulse-file-reader KIND PATH`
// (`impulse-msh-reader msh PATH` for meshes; app/file_reader_main.cpp,
// io/install_layout.hpp), started by argument vector (posix_spawn, never a
// fork of this possibly multi-threaded process). Its protocol: exit 0 and the
// reply (if any) on standard output; exit kCleanErrorExit with the reader's
// message on standard error; anything else (a signal, a sanitizer's exit) is a
// crash. A file that read cleanly, or that impulse wrote itself in this
// process, is remembered (device, inode, size, modification time) and read
// once from then on. A file the project ships, listed with its SHA-256 in the
// SHA256SUMS beside it and unchanged, is read once too (io/shipped_checksums.hpp).
#include <filesystem>
#include <stdexcept>
#include <string>

#include "io/shipped_checksums.hpp"

namespace impulse {

/// The file reader's exit status for a clean error (the reader threw).
inline constexpr int kCleanErrorExit = 3;

/// The reader process died (a signal, or an exit without a result); `what()`
/// says how: "crashed (signal 11, Segmentation fault)" or "stopped without a
/// result (exit status 1)".
class FileReaderCrashed : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The reader program is not where impulse looks for it (io/install_layout.hpp).
class FileReaderMissing : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Reads `path` as `kind` ("trajectory", "dataset", "weights", "msh") in a fresh
/// process and returns what it wrote on standard output. A clean error of the
/// reader is rethrown here as std::runtime_error with its message; a crash
/// throws FileReaderCrashed; a missing reader program, FileReaderMissing
/// saying where it was looked for.
std::string read_in_fresh_process(const std::string& kind, const std::filesystem::path& path);

/// Whether `path`, as it is now, was read cleanly or written by this process.
bool is_known_good(const std::filesystem::path& path);
/// Remembers `path`, as it is now, as read cleanly or written by this process.
void remember_known_good(const std::filesystem::path& path);

/// Returns read(). Unless the file is known good, it is first read as `kind`
/// in a fresh process: if that crashes, throws Error("NAME: the HDF5 library
/// crashed (...) reading the file; it is corrupt"). A clean error there is left
/// for read() to throw here, with its own type and message.
template <typename Error, typename Read>
auto read_guarded(const std::filesystem::path& path, const std::string& kind, Read read) {
  if (!is_known_good(path) && !matches_shipped_checksum(path)) {
    try {
      read_in_fresh_process(kind, path);
    } catch (const FileReaderCrashed& e) {
      throw Error(path.string() + ": the HDF5 library " + e.what() + " reading the file; it is corrupt");
    } catch (const FileReaderMissing& e) {
      throw Error(path.string() + ": " + e.what());
    } catch (const std::exception&) {
      return read();  // the reader's own error, thrown here with its type
    }
  }
  auto result = read();
  remember_known_good(path);
  return result;
}

}  // namespace impulse
