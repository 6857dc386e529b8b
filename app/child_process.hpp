#pragma once
// Running another program from impulse: by an argument vector (posix_spawn), never
// through a shell, so that paths with spaces, quotes or `$` reach it unchanged.
#include <string>
#include <vector>

namespace impulse::app {

struct ChildOptions {
  /// "NAME=value" entries added to (or replacing those of) this process's environment.
  std::vector<std::string> environment;
  bool discard_stderr = false;  ///< the child's standard error to /dev/null
};

/// Runs `program` (an absolute path) with `arguments` (argv[0] first) and waits
/// for it. Returns its exit status, or -1 when it could not be started or did
/// not exit normally (a signal).
int run_child(const std::string& program, const std::vector<std::string>& arguments, const ChildOptions& options = {});

}  // namespace impulse::app
