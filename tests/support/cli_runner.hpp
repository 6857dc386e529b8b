#pragma once
// Runs the `impulse` program from a test and collects its exit code and output.
#include <string>

namespace impulse::testing {

struct CliResult {
  int code = -1;       ///< exit status; -1 when it was killed by a signal (a crash)
  std::string output;  ///< stdout and stderr together
};

/// Runs `binary args` through the shell (stderr merged into stdout).
CliResult run_cli(const std::string& binary, const std::string& args);

}  // namespace impulse::testing
