#include "io/guarded_read.hpp"

#include <sys/stat.h>

#include <cstring>
#include <mutex>
#include <set>
#include <tuple>

#include "io/child_process.hpp"
#include "io/install_layout.hpp"

namespace impulse {
namespace {

/// A file as it is now: a file replaced or rewritten gets another identity.
using FileIdentity = std::tuple<unsigned long, unsigned long, long long, long long, long long>;

bool identity_of(const std::filesystem::path& path, FileIdentity* id) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  *id = {st.st_dev, st.st_ino, st.st_size, st.st_mtim.tv_sec, st.st_mtim.tv_nsec};
  return true;
}

std::mutex known_good_mutex;
std::set<FileIdentity>& known_good() {
  static std::set<FileIdentity> files;
  return files;
}

}  // namespace

bool is_known_good(const std::filesystem::path& path) {
  FileIdentity id;
  if (!identity_of(path, &id)) return false;
  std::lock_guard<std::mutex> lock(known_good_mutex);
  return known_good().count(id) > 0;
}

void remember_known_good(const std::filesystem::path& path) {
  FileIdentity id;
  if (!identity_of(path, &id)) return;
  std::lock_guard<std::mutex> lock(known_good_mutex);
  known_good().insert(id);
}

std::string read_in_fresh_process(const std::string& kind, const std::filesystem::path& path) {
  const std::filesystem::path program = file_reader_program(kind);
  if (program.empty())
    throw FileReaderMissing("cannot check the file: " + file_reader_search_note(kind));
  const ChildResult r = run_child_capturing(program.string(), {program.filename().string(), kind, path.string()});
  switch (r.end) {
    case ChildResult::End::NotStarted:
      throw FileReaderMissing("cannot check the file: " + program.string() + " did not start");
    case ChildResult::End::Signaled:
      throw FileReaderCrashed("crashed (signal " + std::to_string(r.code) + ", " + strsignal(r.code) + ")");
    case ChildResult::End::Exited:
      break;
  }
  if (r.code == kCleanErrorExit) {
    std::string message = r.err;
    while (!message.empty() && message.back() == '\n') message.pop_back();
    throw std::runtime_error(message);
  }
  if (r.code != 0) throw FileReaderCrashed("stopped without a result (exit status " + std::to_string(r.code) + ")");
  return r.out;
}

}  // namespace impulse
