#pragma once
// Trajectory files (HDF5, layout in docs/file-formats.md): topology and rest
// positions once, positions and velocities per recorded frame, diagnostics per
// step, the scene JSON and stepper options as attributes. Written frame by
// frame in HDF5's single-writer/multiple-reader (SWMR) mode and flushed after
// every frame, so an interrupted run leaves a readable file holding every
// finished frame. Readers open the file in SWMR-read mode for the same reason.
// While a writer lives it holds a shared flock(2) on the file, so that
// trajectory_recovery.hpp can tell a live run from one that was killed.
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
  /// Output faults (a full disk, the size limit, an I/O error, the file removed)
  /// throw OutputError and leave the file as it was after the last frame that was
  /// written whole; the writer is then `faulted()` and writes nothing more.
  /// The file stays marked open for SWMR writing: `impulse recover` (or
  /// recover_trajectory(), trajectory_recovery.hpp) makes it an ordinary file.
  void append_frame(long step, const State& state);
  /// Appends one row of diagnostics (same order as the columns; row[0] is the step).
  void append_diagnostics(const std::vector<double>& row);
  void flush();
  /// Closes the file (an ordinary HDF5 file from then on); nothing if faulted.
  void close();
  bool faulted() const;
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

/// Reads a trajectory file, first in a fresh process unless it is known good
/// (io/guarded_read.hpp).
Trajectory read_trajectory(const std::filesystem::path& path);
/// The same read in this process, unguarded: for the file reader program.
Trajectory read_trajectory_in_process(const std::filesystem::path& path);

}  // namespace impulse
