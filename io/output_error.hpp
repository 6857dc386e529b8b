#pragma once
// Output faults: a file impulse writes could not be written (disk full, the
// file-size limit, an I/O error, the output directory removed during a run).
// The CLI turns them into exit code 4 (docs/cli.md) and one line that names the
// file, what was being written and the system's reason; docs/robustness.md has
// the fault table (what each command keeps).
#include <filesystem>
#include <stdexcept>
#include <string>

namespace impulse {

class OutputError : public std::runtime_error {
 public:
  /// "FILE: WHAT: REASON", e.g. "run/trajectory.h5: writing frame 87: File too large".
  OutputError(const std::filesystem::path& file, const std::string& what, const std::string& reason)
      : std::runtime_error(file.string() + ": " + what + ": " + reason), file_(file) {}
  const std::filesystem::path& file() const { return file_; }

 private:
  std::filesystem::path file_;
};

/// strerror(errno_value), e.g. "No space left on device".
std::string system_reason(int errno_value);

/// Writes all of `text` to `file` (a stdio stream of `path`) and flushes it;
/// throws OutputError(path, what, the system's reason) if any byte did not reach
/// the kernel.
void write_all_and_flush(std::FILE* file, const std::string& text, const std::filesystem::path& path,
                         const std::string& what);

/// Writes `text` to PATH.tmp, checked, and renames it to `path`: `path` is
/// either the old file or the whole new one. Throws OutputError (PATH.tmp removed).
void write_text_atomically(const std::filesystem::path& path, const std::string& text, const std::string& what);

/// Throws OutputError(path, what, ...) unless `path` still names the file whose
/// device and inode are `device`, `inode` (it was removed or replaced during a
/// run: whatever is written to it from now on is lost).
void require_still_there(const std::filesystem::path& path, unsigned long device, unsigned long inode,
                         const std::string& what);

}  // namespace impulse
