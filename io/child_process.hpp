#pragma once
// Running another program from impulse: by an argument vector (posix_spawn), never
// through a shell, so that paths with spaces, quotes or `$` reach it unchanged.
// Used for the report generator (`impulse compare`), trajectory recovery, and
// the readers of untrusted files (io/guarded_read.hpp), which must not fork()
// a process that may be running threads.
#include <string>
#include <vector>

namespace impulse {

struct ChildOptions {
  /// "NAME=value" entries added to (or replacing those of) this process's environment.
  std::vector<std::string> environment;
  bool discard_stderr = false;  ///< the child's standard error to /dev/null
};

/// How a child ended, and (run_child_capturing) what it wrote.
struct ChildResult {
  enum class End { NotStarted, Exited, Signaled };
  End end = End::NotStarted;
  int code = 0;  ///< the exit status (Exited) or the signal number (Signaled)
  std::string out, err;  ///< its standard output and error (run_child_capturing only)

  bool succeeded() const { return end == End::Exited && code == 0; }
};

/// Runs `program` (an absolute path) with `arguments` (argv[0] first) and waits
/// for it. Returns its exit status, or -1 when it could not be started or did
/// not exit normally (a signal).
int run_child(const std::string& program, const std::vector<std::string>& arguments, const ChildOptions& options = {});

/// The same, with the child's standard output and error collected (both read
/// as they come, so neither pipe can fill and stall the child).
ChildResult run_child_capturing(const std::string& program, const std::vector<std::string>& arguments,
                                const ChildOptions& options = {});

}  // namespace impulse
