#include "neural/stage_times.hpp"

namespace impulse {

StageTimes::StageTimes(NeuralPhaseTimes* times) : times_(times) {
  if (times_) start_ = std::chrono::steady_clock::now();
}

StageTimes::~StageTimes() {
  if (!times_) return;
  const double wall_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start_).count();
  double* slot[StageCount] = {&times_->matmul_ms, &times_->pointwise_ms, &times_->gather_scatter_ms};
  double total = 0;
  for (const auto& n : ns_) total += double(n.load());
  if (!(total > 0)) {
    times_->pointwise_ms += wall_ms;  // nothing timed inside (no rows): the overhead is pointwise
    return;
  }
  for (int s = 0; s < StageCount; ++s) *slot[s] += wall_ms * double(ns_[s].load()) / total;
}

}  // namespace impulse
