#pragma once
// Progress of a long run on stderr: a bar with steps/s and ETA on a terminal,
// plain lines every 10 % otherwise (logs, CI).
#include <chrono>
#include <cstdio>

namespace impulse::app {

class Progress {
 public:
  Progress(long total, bool quiet);
  void update(long done);
  void finish();

 private:
  long total_;
  bool quiet_, tty_;
  int last_decile_ = -1;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace impulse::app
