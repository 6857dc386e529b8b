#include "io/trajectory_recovery.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <sys/file.h>
#include <unistd.h>

#include "io/hdf5_util.hpp"
#include "io/input_file.hpp"
#include "io/trajectory_file.hpp"

namespace impulse {
namespace {

bool opens(const std::filesystem::path& path, unsigned flags) {
  const hid_t f = H5Fopen(path.c_str(), flags, H5P_DEFAULT);
  if (f < 0) return false;
  H5Fclose(f);
  return true;
}

/// True if another process holds a lock on the file (a live writer's shared
/// flock; a probe for an exclusive one fails then).
bool locked_by_another_process(const std::filesystem::path& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool locked = ::flock(fd, LOCK_EX | LOCK_NB) != 0;
  ::close(fd);
  return locked;
}

/// The file's end of allocation (EOA) as its superblock records it. A flush
/// that failed half-way can leave it beyond the end of the file ("truncated
/// file" to ordinary readers); SWMR readers do not check it.
haddr_t recorded_end(const std::string& name) {
  h5::Handle fapl(h5::check(H5Pcreate(H5P_FILE_ACCESS), "file access list"), H5Pclose);
  hbool_t skip = true;  // H5F_ACS_SKIP_EOF_CHECK_NAME, as `h5clear -z` sets it
  h5::check(H5Pset(fapl, "skip_eof_check", &skip), "skip the end-of-file check");
  h5::Handle file(h5::check(H5Fopen(name.c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, fapl), "open"), H5Fclose);
  haddr_t eoa = 0;
  h5::check(H5Fget_eoa(file, &eoa), "read the end of allocation");
  return eoa;
}

/// Shrinks the datasets of `group` (all but `keep`) to `rows` rows where longer.
void cut_rows(hid_t file, const std::string& group, hsize_t rows, const std::string& keep = "") {
  h5::Handle g(h5::check(H5Gopen2(file, group.c_str(), H5P_DEFAULT), "open /" + group), H5Gclose);
  for (const std::string& name : h5::children(g)) {
    if (name == keep) continue;
    h5::Handle set(h5::check(H5Dopen2(g, name.c_str(), H5P_DEFAULT), "open " + name), H5Dclose);
    std::vector<hsize_t> dims = h5::dataset_dims(g, name);
    if (dims.empty() || dims[0] <= rows) continue;
    dims[0] = rows;
    h5::check(H5Dset_extent(set, dims.data()), "cut /" + group + "/" + name + " to the rows written whole");
  }
}

/// Opens the file read-write with its status flags cleared (as `h5clear -s`)
/// and cuts the row datasets back to /frames/committed (trajectory_file.cpp).
void clear_status_flags_and_cut(const std::string& name) {
  h5::Handle fapl(h5::check(H5Pcreate(H5P_FILE_ACCESS), "file access list"), H5Pclose);
  hbool_t clear = true;  // H5F_ACS_CLEAR_STATUS_FLAGS_NAME (HDF5 1.10's H5Fprivate.h)
  h5::check(H5Pset(fapl, "clear_status_flags", &clear), "ask HDF5 to clear the status flags");
  const hid_t file = h5::check(H5Fopen(name.c_str(), H5F_ACC_RDWR, fapl), "open for recovery");
  try {
    if (h5::exists(file, "frames/committed")) {
      std::vector<long> committed;
      h5::read_ints(file, "frames/committed", &committed);
      if (committed.size() == 2) {
        cut_rows(file, "frames", hsize_t(committed[0]), "committed");
        cut_rows(file, "diagnostics", hsize_t(committed[1]));
      }
    }
  } catch (const std::runtime_error&) {
    H5Fclose(file);
    throw;
  }
  h5::check(H5Fclose(file), "close after clearing the status flags");
}

}  // namespace

TrajectoryOpenState trajectory_open_state(const std::filesystem::path& path) {
  if (!input_file_problem(path, "missing").empty()) return TrajectoryOpenState::Unreadable;
  h5::QuietErrors quiet;
  if (opens(path, H5F_ACC_RDONLY)) return TrajectoryOpenState::Closed;
  if (!opens(path, H5F_ACC_RDONLY | H5F_ACC_SWMR_READ)) return TrajectoryOpenState::Unreadable;
  return locked_by_another_process(path) ? TrajectoryOpenState::BeingWritten : TrajectoryOpenState::LeftOpen;
}

bool recover_trajectory(const std::filesystem::path& path) {
  const std::string name = path.string();
  switch (trajectory_open_state(path)) {
    case TrajectoryOpenState::Closed:
      return false;
    case TrajectoryOpenState::BeingWritten:
      throw TrajectoryError(name + ": a running process is writing it; recover it after that run ends");
    case TrajectoryOpenState::Unreadable:
      throw TrajectoryError(name + ": " + (input_file_problem(path, "no such file").empty()
                                               ? "not a readable HDF5 file"
                                               : input_file_problem(path, "no such file")));
    case TrajectoryOpenState::LeftOpen:
      break;
  }
  h5::QuietErrors quiet;
  try {
    const haddr_t end = recorded_end(name);
    std::error_code ec;
    if (end > std::filesystem::file_size(path, ec) && !ec && ::truncate(name.c_str(), off_t(end)) != 0)
      throw std::runtime_error("cannot extend the file to its recorded end (" + std::to_string(end) +
                               " bytes; the new bytes are a hole, no disk space is used, but the file-size "
                               "limit applies): " + std::strerror(errno));
    clear_status_flags_and_cut(name);
  } catch (const std::runtime_error& e) {
    throw TrajectoryError(name + ": recovery failed: " + e.what());
  }
  if (trajectory_open_state(path) != TrajectoryOpenState::Closed)
    throw TrajectoryError(name + ": recovery failed: the file is still marked open for writing");
  return true;
}

}  // namespace impulse
