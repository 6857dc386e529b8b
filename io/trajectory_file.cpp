#include "io/trajectory_file.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "io/hdf5_util.hpp"
#include "io/input_file.hpp"
#include "io/guarded_read.hpp"
#include "io/output_error.hpp"

namespace impulse {
namespace {

using h5::check;
using h5::Handle;

constexpr const char* kFormat = "impulse.trajectory";
// Version 2 keeps the diagnostics in one (S, C) dataset, /diagnostics/values:
// version 1's one dataset per column cost each frame's flush a chunk and an
// object header per column, 48 of its 59 writes (docs/performance.md, "Process
// times of a run, and the trajectory's diagnostics in one dataset"). Version 1
// files are still read.
constexpr long kFormatVersion = 2;
/// Rows per chunk of /diagnostics/values: each flush writes the last chunk whole.
constexpr hsize_t kDiagnosticChunkRows = 32;

/// Dataset of shape (0, row...) growing along the first axis.
Handle create_extendable(hid_t parent, const std::string& name, hid_t type,
                         const std::vector<hsize_t>& row, hsize_t chunk_rows) {
  std::vector<hsize_t> dims{0}, maxdims{H5S_UNLIMITED}, chunk{chunk_rows};
  for (hsize_t d : row) {
    dims.push_back(d);
    maxdims.push_back(d);
    chunk.push_back(std::max<hsize_t>(d, 1));
  }
  Handle space(check(H5Screate_simple(int(dims.size()), dims.data(), maxdims.data()), name),
               H5Sclose);
  Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), name), H5Pclose);
  H5Pset_chunk(dcpl, int(chunk.size()), chunk.data());
  return Handle(check(H5Dcreate2(parent, name.c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                      "create dataset " + name),
                H5Dclose);
}

/// /frames/committed: int64 (2,), the frames and diagnostics rows that were
/// flushed whole, written after each frame's flush (16 bytes at a fixed place,
/// allocated at creation). A flush that fails half-way can leave the row
/// datasets one row longer than what was written; readers and recovery cut them
/// back to these counts.
Handle create_committed(hid_t frames) {
  const hsize_t dims[1] = {2};
  Handle space(check(H5Screate_simple(1, dims, nullptr), "committed space"), H5Sclose);
  Handle dcpl(check(H5Pcreate(H5P_DATASET_CREATE), "committed"), H5Pclose);
  H5Pset_layout(dcpl, H5D_CONTIGUOUS);
  H5Pset_alloc_time(dcpl, H5D_ALLOC_TIME_EARLY);
  Handle set(check(H5Dcreate2(frames, "committed", H5T_STD_I64LE, space, H5P_DEFAULT, dcpl, H5P_DEFAULT),
                   "create dataset committed"),
             H5Dclose);
  const long zero[2] = {0, 0};
  check(H5Dwrite(set, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, zero), "write committed");
  return set;
}

/// Writes one row at index `at` (growing the dataset to at + 1 rows).
void append_row(hid_t set, hsize_t at, hid_t mem_type, const void* data,
                const std::vector<hsize_t>& row) {
  std::vector<hsize_t> dims{at + 1}, start{at}, count{1};
  for (hsize_t d : row) {
    dims.push_back(d);
    start.push_back(0);
    count.push_back(d);
  }
  check(H5Dset_extent(set, dims.data()), "extend dataset");
  Handle file_space(check(H5Dget_space(set), "dataspace"), H5Sclose);
  H5Sselect_hyperslab(file_space, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  Handle mem_space(check(H5Screate_simple(int(count.size()), count.data(), nullptr), "mem space"),
                   H5Sclose);
  check(H5Dwrite(set, mem_type, mem_space, file_space, H5P_DEFAULT, data), "append row");
}

std::string bodies_json(const Model& model) {
  nlohmann::json bodies = nlohmann::json::array();
  for (const Body& b : model.bodies())
    bodies.push_back({{"name", b.name},
                      {"kind", b.kind == BodyKind::Solid ? "solid" : "shell"},
                      {"first_vertex", b.first_vertex},
                      {"vertex_count", b.vertex_count}});
  return bodies.dump();
}

}  // namespace

struct TrajectoryWriter::Impl {
  std::filesystem::path path;
  Handle file, positions, velocities, steps, times, committed;
  std::vector<std::string> columns;
  Handle diagnostics;  ///< /diagnostics/values, (rows, columns)
  hsize_t vertices = 0, diagnostic_rows = 0;
  int writer_lock = -1;  ///< our own descriptor of the file, holding the live-writer lock
  unsigned long device = 0, inode = 0;
  bool faulted = false;

  /// Leaves the file as it was after its last successful flush (Handle::release).
  void abandon() {
    faulted = true;
    for (Handle* h : {&diagnostics, &positions, &velocities, &steps, &times, &committed, &file}) h->release();
    release_writer_lock();
  }
  void release_writer_lock() {
    if (writer_lock >= 0) ::close(writer_lock);
    writer_lock = -1;
  }
  /// Runs `write`; an HDF5 failure in it abandons the file and becomes an OutputError.
  template <typename Write>
  void guarded(const std::string& what, Write write) {
    if (faulted) throw OutputError(path, what, "an earlier write to this file failed");
    require_still_there(path, device, inode, what);
    try {
      write();
    } catch (const std::runtime_error& e) {  // h5::check's "<call>: <system reason>"
      abandon();
      throw OutputError(path, what, e.what());
    }
  }
};

int take_writer_lock(const std::filesystem::path& path, unsigned long* device, unsigned long* inode) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return -1;
  struct stat st {};
  ::fstat(fd, &st);
  *device = st.st_dev;
  *inode = st.st_ino;
  ::flock(fd, LOCK_SH | LOCK_NB);  // held while the run lives (trajectory_recovery.hpp)
  return fd;
}

TrajectoryWriter::TrajectoryWriter(const std::filesystem::path& path, const Model& model,
                                   const TrajectoryMetadata& meta,
                                   const std::vector<std::string>& diagnostic_columns)
    : impl_(std::make_unique<Impl>()) {
  h5::QuietErrors quiet;
  Impl& s = *impl_;
  s.path = path;
  const std::string name = path.string();
  try {
    Handle fapl(check(H5Pcreate(H5P_FILE_ACCESS), name), H5Pclose);
    H5Pset_libver_bounds(fapl, H5F_LIBVER_LATEST, H5F_LIBVER_LATEST);
    s.file = Handle(check(H5Fcreate(name.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl), "create " + name),
                    H5Fclose);
    h5::write_string_attribute(s.file, "format", kFormat);
    h5::write_int_attribute(s.file, "format_version", kFormatVersion);
    h5::write_string_attribute(s.file, "scene_json", meta.scene_json);
    h5::write_string_attribute(s.file, "scene_file", meta.scene_file);
    h5::write_string_attribute(s.file, "stepper", meta.stepper);
    h5::write_string_attribute(s.file, "stepper_options", meta.stepper_options);
    h5::write_double_attribute(s.file, "dt", meta.dt);

    const hsize_t nv = model.vertex_count();
    s.vertices = nv;
    Handle topo(check(H5Gcreate2(s.file, "topology", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                      "create /topology"),
                H5Gclose);
    std::vector<int> tets, tris;
    for (const Body& b : model.bodies()) {
      for (int t = 0; t < b.tets.rows(); ++t)
        for (int c = 0; c < 4; ++c) tets.push_back(b.tets(t, c));
      for (int t = 0; t < b.triangles.rows(); ++t)
        for (int c = 0; c < 3; ++c) tris.push_back(b.triangles(t, c));
    }
    h5::write_dataset(topo, "tets", H5T_STD_I32LE, {tets.size() / 4, 4}, tets.data());
    h5::write_dataset(topo, "triangles", H5T_STD_I32LE, {tris.size() / 3, 3}, tris.data());
    h5::write_string_attribute(topo, "bodies", bodies_json(model));
    h5::write_dataset(s.file, "rest_positions", H5T_IEEE_F64LE, {nv, 3}, model.rest_positions().data());
    h5::write_dataset(s.file, "masses", H5T_IEEE_F64LE, {nv}, model.masses().data());

    Handle frames(check(H5Gcreate2(s.file, "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                        "create /frames"),
                  H5Gclose);
    s.positions = create_extendable(frames, "positions", H5T_IEEE_F64LE, {nv, 3}, 1);
    s.velocities = create_extendable(frames, "velocities", H5T_IEEE_F64LE, {nv, 3}, 1);
    s.steps = create_extendable(frames, "step", H5T_STD_I64LE, {}, 256);
    s.times = create_extendable(frames, "time", H5T_IEEE_F64LE, {}, 256);
    s.committed = create_committed(frames);

    Handle diag(check(H5Gcreate2(s.file, "diagnostics", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                      "create /diagnostics"),
                H5Gclose);
    nlohmann::json order = diagnostic_columns;
    h5::write_string_attribute(diag, "columns", order.dump());
    s.columns = diagnostic_columns;
    if (!diagnostic_columns.empty())
      s.diagnostics = create_extendable(diag, "values", H5T_IEEE_F64LE, {hsize_t(diagnostic_columns.size())},
                                        kDiagnosticChunkRows);
    check(H5Fstart_swmr_write(s.file), "start SWMR writing");
  } catch (const std::runtime_error& e) {
    s.abandon();
    throw OutputError(path, "creating the trajectory", e.what());
  }
  s.writer_lock = take_writer_lock(path, &s.device, &s.inode);
}

TrajectoryWriter::~TrajectoryWriter() {
  try {
    close();
  } catch (...) {
  }
}

void TrajectoryWriter::append_frame(long step, const State& state) {
  h5::QuietErrors quiet;
  Impl& s = *impl_;
  if (!s.file.valid() && !s.faulted) throw TrajectoryError("trajectory file is closed");
  const hsize_t at = frames_;
  s.guarded("writing frame " + std::to_string(at) + " (step " + std::to_string(step) + ")", [&] {
    append_row(s.positions, at, H5T_NATIVE_DOUBLE, state.x.data(), {s.vertices, 3});
    append_row(s.velocities, at, H5T_NATIVE_DOUBLE, state.v.data(), {s.vertices, 3});
    append_row(s.steps, at, H5T_NATIVE_LONG, &step, {});
    append_row(s.times, at, H5T_NATIVE_DOUBLE, &state.t, {});  // last: it defines the frame count
    check(H5Fflush(s.file, H5F_SCOPE_GLOBAL), "flush");
    const long counts[2] = {long(at) + 1, long(s.diagnostic_rows)};
    check(H5Dwrite(s.committed, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, counts), "mark the frame written");
    check(H5Fflush(s.file, H5F_SCOPE_GLOBAL), "flush");
  });
  ++frames_;
}

void TrajectoryWriter::append_diagnostics(const std::vector<double>& row) {
  h5::QuietErrors quiet;
  Impl& s = *impl_;
  if (row.size() != s.columns.size())
    throw TrajectoryError("diagnostics row has " + std::to_string(row.size()) + " values, expected " +
                          std::to_string(s.columns.size()));
  s.guarded("writing the diagnostics of step " + std::to_string(long(row[0])), [&] {
    if (!row.empty())
      append_row(s.diagnostics, s.diagnostic_rows, H5T_NATIVE_DOUBLE, row.data(), {hsize_t(row.size())});
  });
  ++s.diagnostic_rows;
}

void TrajectoryWriter::flush() {
  Impl& s = *impl_;
  if (s.file.valid()) s.guarded("flushing", [&] { check(H5Fflush(s.file, H5F_SCOPE_GLOBAL), "flush"); });
}

bool TrajectoryWriter::faulted() const { return impl_->faulted; }

void TrajectoryWriter::close() {
  h5::QuietErrors quiet;
  Impl& s = *impl_;
  if (!s.file.valid()) return;  // closed, or abandoned after a fault
  flush();
  s.guarded("closing", [&] {
    const long counts[2] = {frames_, long(s.diagnostic_rows)};
    check(H5Dwrite(s.committed, H5T_NATIVE_LONG, H5S_ALL, H5S_ALL, H5P_DEFAULT, counts), "mark the rows written");
    for (Handle* h : {&s.diagnostics, &s.positions, &s.velocities, &s.steps, &s.times, &s.committed}) h->reset();
    const hid_t file = s.file.get();
    s.file.release();
    check(H5Fclose(file), "close");
  });
  s.release_writer_lock();
  remember_known_good(s.path);  // written by this process: read once (io/guarded_read.hpp)
}

namespace {

/// The diagnostics columns of t.diagnostic_columns into t.diagnostics, at most
/// `committed` rows: from /diagnostics/values (format version 2) or from one
/// dataset per column (version 1, and files written by other programs).
void read_diagnostics(hid_t diag, size_t committed, Trajectory* t) {
  const size_t columns = t->diagnostic_columns.size();
  size_t rows = committed;
  if (h5::exists(diag, "values")) {
    std::vector<double> values;
    std::vector<hsize_t> dims;
    h5::read_doubles(diag, "values", &values, &dims);
    if (dims.size() != 2 || dims[1] != columns)
      throw std::runtime_error("diagnostics/values must be (rows, " + std::to_string(columns) +
                               "), one column per name in its attribute 'columns'");
    rows = std::min<size_t>(rows, dims[0]);
    for (size_t c = 0; c < columns; ++c) {
      std::vector<double>& column = t->diagnostics[t->diagnostic_columns[c]];
      column.resize(rows);
      for (size_t r = 0; r < rows; ++r) column[r] = values[r * columns + c];
    }
    return;
  }
  for (const auto& c : t->diagnostic_columns) {
    h5::read_doubles(diag, c, &t->diagnostics[c]);
    rows = std::min(rows, t->diagnostics[c].size());
  }
  for (auto& [c, v] : t->diagnostics) v.resize(rows);
}

}  // namespace

Trajectory read_trajectory_in_process(const std::filesystem::path& path) {
  h5::QuietErrors quiet;
  const std::string name = path.string();
  if (const std::string why = input_file_problem(path, "no such file"); !why.empty())
    throw TrajectoryError(name + ": " + why);
  Trajectory t;
  try {
    Handle file(check(H5Fopen(name.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT),
                      "not a readable HDF5 file"),
                H5Fclose);
    if (!h5::has_attribute(file, "format") || h5::read_string_attribute(file, "format") != kFormat)
      throw std::runtime_error("not an impulse trajectory (attribute 'format' is not '" +
                               std::string(kFormat) + "')");
    for (const auto& a : h5::attribute_names(file)) {
      if (a == "dt") t.attributes[a] = std::to_string(h5::read_double_attribute(file, a));
      else if (a == "format_version") t.attributes[a] = std::to_string(h5::read_int_attribute(file, a));
      else t.attributes[a] = h5::read_string_attribute(file, a);
    }
    std::vector<double> d;
    std::vector<long> l;
    std::vector<hsize_t> dims;
    h5::read_doubles(file, "rest_positions", &d, &dims);
    if (dims.size() != 2 || dims[1] != 3) throw std::runtime_error("rest_positions must be (V, 3)");
    const long nv = dims.at(0);
    h5::require_finite(d, "rest_positions", 3);
    t.rest_positions = Eigen::Map<Positions>(d.data(), nv, 3);
    h5::read_doubles(file, "masses", &d);
    if (long(d.size()) != nv) throw std::runtime_error("masses must have one entry per vertex");
    t.masses = Eigen::Map<Eigen::VectorXd>(d.data(), d.size());
    h5::read_ints(file, "topology/tets", &l, &dims);
    if (dims.size() != 2 || (dims[0] > 0 && dims[1] != 4)) throw std::runtime_error("topology/tets must be (n, 4)");
    h5::require_vertex_indices(l, "topology/tets", nv);
    t.tets.resize(dims.at(0), 4);
    for (size_t k = 0; k < l.size(); ++k) t.tets(k / 4, k % 4) = int(l[k]);
    h5::read_ints(file, "topology/triangles", &l, &dims);
    if (dims.size() != 2 || (dims[0] > 0 && dims[1] != 3)) throw std::runtime_error("topology/triangles must be (n, 3)");
    h5::require_vertex_indices(l, "topology/triangles", nv);
    t.triangles.resize(dims.at(0), 3);
    for (size_t k = 0; k < l.size(); ++k) t.triangles(k / 3, k % 3) = int(l[k]);
    {
      Handle topo(check(H5Gopen2(file, "topology", H5P_DEFAULT), "open /topology"), H5Gclose);
      t.bodies_json = h5::read_string_attribute(topo, "bodies");
    }
    std::vector<double> times, pos, vel;
    h5::read_doubles(file, "frames/time", &times);
    h5::read_ints(file, "frames/step", &l);
    h5::read_doubles(file, "frames/positions", &pos);
    h5::read_doubles(file, "frames/velocities", &vel);
    // A run killed mid-frame may have grown some datasets one row further than
    // `time`; the frame count is that of the shortest.
    const size_t frame_size = size_t(nv) * 3;
    std::vector<long> committed{long(times.size()), std::numeric_limits<long>::max()};
    if (h5::exists(file, "frames/committed")) h5::read_ints(file, "frames/committed", &committed);
    if (committed.size() != 2 || committed[0] < 0 || committed[1] < 0)
      throw std::runtime_error("frames/committed must be two non-negative counts");
    const size_t frames = std::min({times.size(), l.size(), pos.size() / frame_size,
                                    vel.size() / frame_size, size_t(committed[0])});
    pos.resize(frames * frame_size);
    vel.resize(frames * frame_size);
    h5::require_finite(pos, "frames/positions (rows are frame * V + vertex)", 3);
    h5::require_finite(vel, "frames/velocities (rows are frame * V + vertex)", 3);
    for (size_t f = 0; f < frames; ++f) {
      t.times.push_back(times[f]);
      t.steps.push_back(l[f]);
      t.positions.push_back(Eigen::Map<Positions>(pos.data() + f * frame_size, nv, 3));
      t.velocities.push_back(Eigen::Map<Positions>(vel.data() + f * frame_size, nv, 3));
    }
    Handle diag(check(H5Gopen2(file, "diagnostics", H5P_DEFAULT), "open /diagnostics"), H5Gclose);
    t.diagnostic_columns = nlohmann::json::parse(h5::read_string_attribute(diag, "columns"))
                               .get<std::vector<std::string>>();
    read_diagnostics(diag, size_t(committed[1]), &t);
  } catch (const TrajectoryError&) {
    throw;
  } catch (const std::exception& e) {
    throw TrajectoryError(name + ": " + e.what());
  }
  return t;
}

Trajectory read_trajectory(const std::filesystem::path& path) {
  return read_guarded<TrajectoryError>(path, "trajectory", [&] { return read_trajectory_in_process(path); });
}

}  // namespace impulse
