// `impulse recover FILE`: make a trajectory left open by a killed, crashed or
// faulted run an ordinary HDF5 file (scenes/trajectory_recovery.hpp).
#include <fcntl.h>
#include <spawn.h>
#include <unistd.h>
#include <sys/wait.h>

#include <cerrno>
#include <cstdio>

#include "app/commands.hpp"
#include "scenes/trajectory_file.hpp"
#include "scenes/trajectory_recovery.hpp"

extern char** environ;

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
  std::string self = "/proc/self/exe", name = "impulse", command = "recover", quiet = "--quiet";
  std::string path = file;
  char* argv[] = {name.data(), command.data(), quiet.data(), path.data(), nullptr};
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  const int spawned = posix_spawn(&pid, self.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (spawned != 0) return false;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) && WEXITSTATUS(status) == kOk;
}

}  // namespace impulse::app
