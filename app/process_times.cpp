#include "app/process_times.hpp"

#include <sys/resource.h>

#include <cstdio>

namespace impulse::app {
namespace {

double seconds(const timeval& t) { return double(t.tv_sec) + 1e-6 * double(t.tv_usec); }

}  // namespace

ProcessTimes process_times_now() {
  ProcessTimes t;
  rusage usage{};
  if (getrusage(RUSAGE_SELF, &usage) == 0) {
    t.user_s = seconds(usage.ru_utime);
    t.system_s = seconds(usage.ru_stime);
  }
  t.at = std::chrono::steady_clock::now();
  return t;
}

std::string describe_run_times(const RunTimes& t) {
  const auto wall = [](const ProcessTimes& a, const ProcessTimes& b) {
    return std::chrono::duration<double>(b.at - a.at).count();
  };
  const auto span = [&](const ProcessTimes& a, const ProcessTimes& b) {
    const double w = wall(a, b), system = b.system_s - a.system_s;
    char text[160];
    std::snprintf(text, sizeof text, "wall %.3f s, user %.3f s, system %.3f s (%.0f %% of wall)", w,
                  b.user_s - a.user_s, system, w > 0.0 ? 100.0 * system / w : 0.0);
    return std::string(text);
  };
  char start[96];
  std::snprintf(start, sizeof start, "user %.3f s, system %.3f s", t.first_step.user_s, t.first_step.system_s);
  return "process times       before the first step: " + std::string(start) + "\n" +
         "                    the first step: " + span(t.first_step, t.second_step) + "\n" +
         "                    the other steps: " + span(t.second_step, t.end) + "\n";
}

}  // namespace impulse::app
