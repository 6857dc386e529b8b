#pragma once
// Phase times of a fused, parallel network kernel (neural/mlp.hpp's row blocks).
//
// Inside one kernel the matrix products, pointwise passes and gathers of a row
// block follow each other on one thread while other threads run other blocks,
// so no single wall clock can time a phase. Each block therefore times its
// stages on its own thread; at the end of the kernel its wall time is divided
// among NeuralPhaseTimes' matmul / pointwise / gather_scatter in proportion to
// the stage times summed over all threads. The phases then still add up to the
// kernel's wall time.
#include <array>
#include <atomic>
#include <chrono>

#include "sim/stepper.hpp"

namespace impulse {

/// Stages are timed in one row block of every kTimedBlockEvery (blocks 0,
/// kTimedBlockEvery, ...; for_each_row_block in neural/mlp.hpp marks them),
/// and the kernel's wall time is split by those blocks' shares. Timing every
/// block took two clock reads and an atomic add on a line both cores write
/// per stage, about 8 per block: 12 % of the shipped network's Armadillo step
/// and 8 % of a 514-vertex cloth's (docs/performance.md, "Stage times from
/// one block in 32"). The blocks of a kernel do the same work on
/// different rows, so a sample of them gives the same shares.
constexpr long kTimedBlockEvery = 32;

/// Whether the calling thread is in a row block whose stages are timed (true
/// outside any block).
inline thread_local bool t_stages_timed = true;

class StageTimes {
 public:
  enum Stage { Matmul, Pointwise, Gather, StageCount };

  /// Starts the kernel's wall clock; times null: nothing is timed.
  explicit StageTimes(NeuralPhaseTimes* times);
  /// Adds the kernel's wall time to *times, split by the stages' shares.
  ~StageTimes();
  StageTimes(const StageTimes&) = delete;
  StageTimes& operator=(const StageTimes&) = delete;

  bool enabled() const { return times_ != nullptr; }
  void add(Stage stage, std::chrono::steady_clock::duration d) {
    ns_[stage].fetch_add(std::chrono::duration_cast<std::chrono::nanoseconds>(d).count(), std::memory_order_relaxed);
  }

  /// Times one stage of one block, on the calling thread.
  class Scope {
   public:
    Scope(StageTimes& owner, Stage stage) : owner_(owner), stage_(stage), on_(owner.enabled() && t_stages_timed) {
      if (on_) start_ = std::chrono::steady_clock::now();
    }
    ~Scope() {
      if (on_) owner_.add(stage_, std::chrono::steady_clock::now() - start_);
    }
    Scope(const Scope&) = delete;
    Scope& operator=(const Scope&) = delete;

   private:
    StageTimes& owner_;
    Stage stage_;
    bool on_;
    std::chrono::steady_clock::time_point start_{};
  };

 private:
  NeuralPhaseTimes* times_;
  std::chrono::steady_clock::time_point start_;
  std::array<std::atomic<long long>, StageCount> ns_{};
};

}  // namespace impulse
