#pragma once
// Accumulating wall-clock timers for the parts of a step (StepStats).
#include <chrono>

namespace impulse {

/// Adds the milliseconds from its construction to its destruction to *total_ms
/// (nothing when total_ms is null).
class PhaseClock {
 public:
  explicit PhaseClock(double* total_ms) : total_ms_(total_ms), start_(std::chrono::steady_clock::now()) {}
  ~PhaseClock() {
    if (total_ms_)
      *total_ms_ += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  }
  PhaseClock(const PhaseClock&) = delete;
  PhaseClock& operator=(const PhaseClock&) = delete;

 private:
  double* total_ms_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace impulse
