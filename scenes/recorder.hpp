#pragma once
// Records a run into an output directory: trajectory.h5 (every `every`-th
// step's state, every step's diagnostics), trajectory.xdmf, diagnostics.csv
// (one row per step, flushed), and optionally per-frame OBJ/PLY surfaces.
// Every file is valid at every moment and they agree: a step's diagnostics
// rows are written after its frame (on steps that record one), and the XDMF
// lists a frame once it is in trajectory.h5. An output fault throws
// OutputError (output_error.hpp) and leaves the files as they were before the
// step that failed.
#include <cstdio>
#include <filesystem>
#include <memory>

#include "scenes/scene_builder.hpp"
#include "io/trajectory_file.hpp"
#include "io/xdmf_writer.hpp"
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
  /// Throws OutputError; the Recorder then records nothing more.
  void record(long step, const State& state, const StepStats& stats);
  /// Closes the files and rewrites the XDMF sidecar for the frames written.
  /// After an output fault it closes what can still be closed and keeps the
  /// sidecar as appended. Throws OutputError if closing a file fails.
  void finish();
  long frames() const;
  /// Time of the last frame in trajectory.h5 (0 if none).
  double last_frame_time() const;
  /// Step of the last row of diagnostics.csv (-1 if none).
  long last_diagnostics_step() const { return last_csv_step_; }
  /// True after an output fault in trajectory.h5: the file keeps its frames but
  /// is still marked open for writing (trajectory_recovery.hpp).
  bool trajectory_needs_recovery() const;
  const std::filesystem::path& directory() const { return dir_; }
  std::filesystem::path trajectory_path() const { return dir_ / "trajectory.h5"; }

 private:
  void write_csv_row(const std::vector<double>& row);
  void write_surfaces(const State& state);

  std::filesystem::path dir_;
  const BuiltScene& scene_;
  OutputSpec output_;
  std::unique_ptr<TrajectoryWriter> trajectory_;
  std::unique_ptr<XdmfSidecar> sidecar_;
  FILE* csv_ = nullptr;
  TriList surface_;
  long last_csv_step_ = -1;
  bool faulted_ = false;
  bool finished_ = false;
};

}  // namespace impulse
