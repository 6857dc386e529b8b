#pragma once
// A trajectory whose writer did not close it (the run was killed, crashed, or
// stopped on an output fault) keeps every frame it flushed, but its superblock
// still says "open for SWMR writing": impulse and other SWMR readers read it,
// while ordinary HDF5 readers (h5py without swmr=True, h5dump, ParaView through
// trajectory.xdmf) refuse it with "file is already open for write". Recovery
// clears those status flags in place, as HDF5's `h5clear -s` does, after
// extending a file that a half-done flush left shorter than its superblock
// says (a hole: no disk space used), and cuts the row datasets back to the rows
// written whole (/frames/committed). It writes a few hundred bytes of metadata.
#include <filesystem>

namespace impulse {

enum class TrajectoryOpenState {
  Closed,        ///< an ordinary HDF5 file
  BeingWritten,  ///< a live writer holds it (its shared flock, trajectory_file.hpp)
  LeftOpen,      ///< marked open for writing, and no writer lives: recover it
  Unreadable,    ///< not an HDF5 file impulse can open at all
};

TrajectoryOpenState trajectory_open_state(const std::filesystem::path& path);

/// Clears the status flags of a LeftOpen trajectory so that every HDF5 reader
/// opens it. Throws TrajectoryError naming the file if it is being written, is
/// unreadable, or the flags cannot be cleared. Returns false if the file was
/// already closed (nothing to do).
bool recover_trajectory(const std::filesystem::path& path);

}  // namespace impulse
