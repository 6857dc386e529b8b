#include "io/output_error.hpp"

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <sys/stat.h>

namespace impulse {

std::string system_reason(int errno_value) { return std::strerror(errno_value); }

void write_all_and_flush(std::FILE* file, const std::string& text, const std::filesystem::path& path,
                         const std::string& what) {
  errno = 0;
  const size_t written = std::fwrite(text.data(), 1, text.size(), file);
  if (written != text.size() || std::fflush(file) != 0) {
    const int e = errno ? errno : EIO;
    std::clearerr(file);
    throw OutputError(path, what, system_reason(e));
  }
}

void write_text_atomically(const std::filesystem::path& path, const std::string& text, const std::string& what) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  std::FILE* out = std::fopen(tmp.c_str(), "w");
  if (!out) throw OutputError(tmp, what, system_reason(errno));
  std::error_code ec;
  try {
    write_all_and_flush(out, text, tmp, what);
  } catch (const OutputError&) {
    std::fclose(out);
    std::filesystem::remove(tmp, ec);
    throw;
  }
  if (std::fclose(out) != 0) {
    const int e = errno;
    std::filesystem::remove(tmp, ec);
    throw OutputError(tmp, what, system_reason(e));
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::filesystem::remove(tmp, ec);
    throw OutputError(path, what, "renaming " + tmp.string() + ": " + ec.message());
  }
}

void require_still_there(const std::filesystem::path& path, unsigned long device, unsigned long inode,
                         const std::string& what) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0)
    throw OutputError(path, what,
                      "the file was removed during the run (" + system_reason(errno) +
                          "); what is written from now on would be lost");
  if (st.st_dev != device || st.st_ino != inode)
    throw OutputError(path, what, "the file was replaced by another during the run");
}

}  // namespace impulse
