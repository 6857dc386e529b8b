#pragma once
// Trajectory files (HDF5, layout in docs/file-formats.md): topology and rest
// positions once, positions and velocities per recorded frame, diagnostics per
// step, the scene JSON and stepper options as attributes. Written frame by
// frame in HDF5's single-writer/multiple-reader (SWMR) mode and flushed after
// every frame, so an interrupted run leaves a readable file holding every
// finished frame. Readers open the file in SWMR-read mode for the same reason.
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sim/model.hpp"

namespace impulse {

class TrajectoryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct TrajectoryMetadata {
  std::string scene_json;       ///< the scene file's JSON
  std::string scene_file;
  std::string stepper;
  std::string stepper_options;  ///< JSON
  double dt = 0.0;
};

class TrajectoryWriter {
 public:
  /// Creates `path` (an existing file is replaced; callers decide whether that
  /// is allowed). `diagnostic_columns` names the per-step diagnostics.
  TrajectoryWriter(const std::filesystem::path& path, const Model& model,
                   const TrajectoryMetadata& meta, const std::vector<std::string>& diagnostic_columns);
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;

  /// Appends one frame (state at a recorded step) and flushes.
  void append_frame(long step, const State& state);
  /// Appends one row of diagnostics (same order as the columns).
  void append_diagnostics(const std::vector<double>& row);
  void flush();
  void close();
  long frame_count() const { return frames_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  long frames_ = 0;
};

/// A trajectory read back (whole file in memory; for tests, `impulse info`
/// and the Python API's readers).
struct Trajectory {
  std::map<std::string, std::string> attributes;
  Positions rest_positions;
  Eigen::VectorXd masses;
  TetList tets;
  TriList triangles;
  std::string bodies_json;
  std::vector<long> steps;
  std::vector<double> times;
  std::vector<Positions> positions, velocities;
  std::vector<std::string> diagnostic_columns;
  std::map<std::string, std::vector<double>> diagnostics;
};

Trajectory read_trajectory(const std::filesystem::path& path);

}  // namespace impulse
