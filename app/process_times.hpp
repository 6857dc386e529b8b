#pragma once
// CPU time of the whole process (every thread), split at the first step, so
// that `impulse run` can say how much of a run's system time is starting the
// program (dynamic loading, reading the scene and the weights, first touches
// of the heap) and how much the steps themselves spend in the kernel (thread
// pools waking and yielding, the per-frame trajectory writes). getrusage(2)
// with RUSAGE_SELF counts every thread, finished ones included, from exec.
#include <chrono>
#include <string>

namespace impulse::app {

struct ProcessTimes {
  double user_s = 0.0;    // CPU time in user mode, all threads [s]
  double system_s = 0.0;  // CPU time in the kernel on the process's behalf [s]
  std::chrono::steady_clock::time_point at;
};

ProcessTimes process_times_now();

/// The times at three points of a run: the first step's start, its end (the
/// first step builds what the stepper keeps: layouts, the symbolic
/// factorization, the network's workspaces), and the run's end.
struct RunTimes {
  ProcessTimes first_step, second_step, end;
};

/// Three lines: before the first step (CPU times since exec, the loader
/// included), the first step, and the other steps (with their system time's
/// share of their wall time).
std::string describe_run_times(const RunTimes& t);

}  // namespace impulse::app
