// `impulse recover FILE`: make a trajectory left open by a killed, crashed or
// faulted run an ordinary HDF5 file (io/trajectory_recovery.hpp).
#include <cstdio>

#include "io/child_process.hpp"
#include "app/commands.hpp"
#include "io/trajectory_file.hpp"
#include "io/trajectory_recovery.hpp"

namespace impulse::app {

void add_recover_command(CLI::App& app, RecoverArgs* a) {
  CLI::App* r = app.add_subcommand(
      "recover", "Make a trajectory.h5 left open by a killed or failed run readable by every HDF5 reader");
  r->add_option("file", a->file, "trajectory.h5")->required();
  r->add_flag("--quiet", a->quiet, "Print nothing on success");
}

int recover_command(const RecoverArgs& a) {
  try {
    const bool changed = recover_trajectory(a.file);
    if (!a.quiet)
      std::printf(changed ? "%s: recovered; every HDF5 reader opens it now\n"
                          : "%s: already closed; nothing to do\n",
                  a.file.c_str());
    return kOk;
  } catch (const TrajectoryError& e) {
    std::fprintf(stderr, "impulse recover: %s\n", e.what());
    return kInvalidInput;
  }
}

bool recover_in_new_process(const std::string& file) {
  ChildOptions quiet;
  quiet.discard_stderr = true;
  return run_child("/proc/self/exe", {"impulse", "recover", "--quiet", file}, quiet) == kOk;
}

}  // namespace impulse::app
