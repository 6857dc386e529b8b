#include "io/child_process.hpp"

#include <fcntl.h>
#include <poll.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

extern char** environ;

namespace impulse {
namespace {

std::string variable_name(const std::string& entry) { return entry.substr(0, entry.find('=')); }

/// This process's environment with `overrides` replacing entries of the same name.
std::vector<std::string> child_environment(const std::vector<std::string>& overrides) {
  std::vector<std::string> env;
  for (char** e = environ; e != nullptr && *e != nullptr; ++e) {
    const std::string entry = *e;
    bool replaced = false;
    for (const std::string& o : overrides) replaced = replaced || variable_name(o) == variable_name(entry);
    if (!replaced) env.push_back(entry);
  }
  env.insert(env.end(), overrides.begin(), overrides.end());
  return env;
}

std::vector<char*> pointers(std::vector<std::string>& strings) {
  std::vector<char*> p;
  for (std::string& s : strings) p.push_back(s.data());
  p.push_back(nullptr);
  return p;
}

/// Both pipes to their end, whichever the child writes to first.
void drain(int out_fd, int err_fd, std::string* out, std::string* err) {
  pollfd fds[2] = {{out_fd, POLLIN, 0}, {err_fd, POLLIN, 0}};
  std::string* sink[2] = {out, err};
  int open_pipes = 2;
  char buf[1 << 16];
  while (open_pipes > 0) {
    if (poll(fds, 2, -1) < 0) {
      if (errno == EINTR) continue;
      return;
    }
    for (int k = 0; k < 2; ++k) {
      if (fds[k].fd < 0 || fds[k].revents == 0) continue;
      const ssize_t n = read(fds[k].fd, buf, sizeof(buf));
      if (n < 0 && errno == EINTR) continue;
      if (n > 0) {
        sink[k]->append(buf, size_t(n));
        continue;
      }
      fds[k].fd = -1;  // end of file (or an error): poll ignores negative descriptors
      --open_pipes;
    }
  }
}

ChildResult wait_for(pid_t pid) {
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  ChildResult r;
  if (WIFEXITED(status)) {
    r.end = ChildResult::End::Exited;
    r.code = WEXITSTATUS(status);
  } else if (WIFSIGNALED(status)) {
    r.end = ChildResult::End::Signaled;
    r.code = WTERMSIG(status);
  }
  return r;
}

/// Spawns the child with `actions`; -1 when it could not be started.
pid_t spawn(const std::string& program, const std::vector<std::string>& arguments, const ChildOptions& options,
            posix_spawn_file_actions_t* actions) {
  std::vector<std::string> args = arguments, env = child_environment(options.environment);
  std::vector<char*> argv = pointers(args), envp = pointers(env);
  if (options.discard_stderr) posix_spawn_file_actions_addopen(actions, STDERR_FILENO, "/dev/null", O_WRONLY, 0);
  pid_t pid = 0;
  return posix_spawn(&pid, program.c_str(), actions, nullptr, argv.data(), envp.data()) == 0 ? pid : -1;
}

}  // namespace

int run_child(const std::string& program, const std::vector<std::string>& arguments, const ChildOptions& options) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  const pid_t pid = spawn(program, arguments, options, &actions);
  posix_spawn_file_actions_destroy(&actions);
  if (pid < 0) return -1;
  const ChildResult r = wait_for(pid);
  return r.end == ChildResult::End::Exited ? r.code : -1;
}

ChildResult run_child_capturing(const std::string& program, const std::vector<std::string>& arguments,
                                const ChildOptions& options) {
  int out[2], err[2];
  if (pipe2(out, O_CLOEXEC) != 0) return {};
  if (pipe2(err, O_CLOEXEC) != 0) {
    close(out[0]);
    close(out[1]);
    return {};
  }
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, out[1], STDOUT_FILENO);  // dup2 clears O_CLOEXEC
  posix_spawn_file_actions_adddup2(&actions, err[1], STDERR_FILENO);
  const pid_t pid = spawn(program, arguments, options, &actions);
  posix_spawn_file_actions_destroy(&actions);
  close(out[1]);
  close(err[1]);
  ChildResult r;
  if (pid >= 0) {
    std::string o, e;
    drain(out[0], err[0], &o, &e);
    r = wait_for(pid);
    r.out = std::move(o);
    r.err = std::move(e);
  }
  close(out[0]);
  close(err[0]);
  return r;
}

}  // namespace impulse
