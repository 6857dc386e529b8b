#pragma once
// XDMF 3 sidecar for a trajectory file, so that ParaView (and VisIt) open the
// HDF5 trajectory directly as a time series: a temporal collection with one
// grid per frame (tets and triangles as separate grids), geometry and velocity
// read from hyperslabs of /frames/positions and /frames/velocities.
#include <filesystem>
#include <string>
#include <vector>

namespace impulse {

struct XdmfTopology {
  long vertices = 0;
  long tets = 0;
  long triangles = 0;
};

/// Writes `xdmf_path` referencing datasets of `h5_name` (a path relative to the
/// XDMF file) for frames with the given times. Written to a temporary file and
/// renamed, so the sidecar is never half-written. Throws OutputError.
void write_xdmf(const std::filesystem::path& xdmf_path, const std::string& h5_name,
                const XdmfTopology& topology, const std::vector<double>& times);

/// The sidecar of a run in progress, valid XML listing exactly the frames
/// appended so far at every moment: each frame's grid is written in place over
/// the closing tags, followed by them again, and a failed write (a full disk,
/// the size limit) puts the previous closing tags back and truncates the file to
/// its previous, valid, length. Frame f's hyperslabs declare the datasets'
/// first f + 1 rows (all of them exist when the frame is appended); `finish`
/// rewrites the file with the final row count.
class XdmfSidecar {
 public:
  /// Creates `xdmf_path` with no frames. Throws OutputError.
  XdmfSidecar(const std::filesystem::path& xdmf_path, const std::string& h5_name, const XdmfTopology& topology);
  ~XdmfSidecar();
  XdmfSidecar(const XdmfSidecar&) = delete;
  XdmfSidecar& operator=(const XdmfSidecar&) = delete;

  /// Adds the frame at `time` (the trajectory's frame number times().size()).
  /// Throws OutputError; the file then still lists the frames before it.
  void append(double time);
  /// Rewrites the whole file for the frames appended (write_xdmf). If that
  /// cannot be written the appended file, equally valid, is kept and false returned.
  bool finish();
  const std::vector<double>& times() const { return times_; }

 private:
  void write_at(long offset, const std::string& text, const std::string& what);

  std::filesystem::path path_;
  std::string h5_name_;
  XdmfTopology topology_;
  std::vector<double> times_;
  int fd_ = -1;
  long size_ = 0;  ///< bytes of valid content
};

}  // namespace impulse
