#pragma once
// XDMF 3 sidecar for a trajectory file, so that ParaView (and VisIt) open the
// HDF5 trajectory directly as a time series: a temporal collection with one
// grid per frame (tets and triangles as separate grids), geometry and velocity
// read from hyperslabs of /frames/positions and /frames/velocities.
#include <filesystem>
#include <vector>

namespace impulse {

struct XdmfTopology {
  long vertices = 0;
  long tets = 0;
  long triangles = 0;
};

/// Writes `xdmf_path` referencing datasets of `h5_name` (a path relative to the
/// XDMF file) for frames with the given times. Written to a temporary file and
/// renamed, so the sidecar is never half-written.
void write_xdmf(const std::filesystem::path& xdmf_path, const std::string& h5_name,
                const XdmfTopology& topology, const std::vector<double>& times);

}  // namespace impulse
