#pragma once
// Records a run into an output directory: trajectory.h5 (every `every`-th
// step's state, every step's diagnostics), trajectory.xdmf, diagnostics.csv
// (one row per step, flushed), and optionally per-frame OBJ/PLY surfaces.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "scenes/scene_builder.hpp"
#include "scenes/trajectory_file.hpp"
#include "sim/diagnostics.hpp"
#include "sim/stepper.hpp"

namespace impulse {

/// Column names of diagnostics.csv and /diagnostics (in this order).
const std::vector<std::string>& diagnostic_columns();
/// One row of diagnostics for the state after `step` steps.
std::vector<double> diagnostic_row(long step, const Diagnostics& d, const StepStats& stats,
                                   const ContactStats& contact);

class Recorder {
 public:
  Recorder(const std::filesystem::path& directory, const BuiltScene& scene,
           const std::string& stepper, const nlohmann::json& stepper_options);
  ~Recorder();

  /// Records the state after `step` steps (step 0: the initial state).
  void record(long step, const State& state, const StepStats& stats);
  /// Closes the files and writes the XDMF sidecar for the frames written.
  void finish();
  long frames() const;
  const std::filesystem::path& directory() const { return dir_; }

 private:
  void write_sidecar();

  std::filesystem::path dir_;
  const BuiltScene& scene_;
  OutputSpec output_;
  std::unique_ptr<TrajectoryWriter> trajectory_;
  FILE* csv_ = nullptr;
  std::vector<double> times_;
  TriList surface_;
  bool finished_ = false;
};

}  // namespace impulse
