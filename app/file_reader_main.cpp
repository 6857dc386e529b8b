// impulse-file-reader KIND PATH: reads one file the way impulse does, in a
// process of its own, for the guarded readers (io/guarded_read.hpp). A
// third-party reader that crashes on a corrupt file (Gmsh, HDF5) then ends
// this process, not impulse.
//
//   KIND   trajectory | dataset | weights   read and validate; no output
//          msh                              Gmsh's view of the mesh, packed, on
//                                           standard output (mesh/tet_mesh_io.hpp)
//
// Built twice (app/CMakeLists.txt): impulse-file-reader reads the HDF5 kinds
// and links no Gmsh; impulse-msh-reader (IMPULSE_MSH_READER) reads msh, and
// its start-up pays for Gmsh's libraries (io/install_layout.hpp).
//
// Exit status: 0 read; 3 (kCleanErrorExit) the reader's error, its message on
// standard error; 2 a bad command line. Anything else, or a signal, is a crash.
#include <unistd.h>

#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "io/guarded_read.hpp"
#ifdef IMPULSE_MSH_READER
#include "mesh/meshing.hpp"
#else
#include "io/dataset_file.hpp"
#include "io/trajectory_file.hpp"
#include "io/weights_file.hpp"
#endif

namespace {

bool write_all(int fd, const std::string& bytes) {
  for (size_t done = 0; done < bytes.size();) {
    const ssize_t n = write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += size_t(n);
  }
  return true;
}

/// The reply for KIND, or throws the reader's error; false for an unknown KIND.
#ifdef IMPULSE_MSH_READER
constexpr const char* kProgram = "impulse-msh-reader";
constexpr const char* kKinds = "msh";
bool read_as(const std::string& kind, const std::string& path, std::string* reply) {
  if (kind != "msh") return false;
  *reply = impulse::meshing::read_msh_packed_in_process(path);
  return true;
}
#else
constexpr const char* kProgram = "impulse-file-reader";
constexpr const char* kKinds = "trajectory|dataset|weights";
bool read_as(const std::string& kind, const std::string& path, std::string*) {
  if (kind == "trajectory") impulse::read_trajectory_in_process(path);
  else if (kind == "dataset") impulse::read_dataset_in_process(path);
  else if (kind == "weights") impulse::read_weights_in_process(path);
  else return false;
  return true;
}
#endif

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s %s PATH\n", kProgram, kKinds);
    return 2;
  }
  // The reply goes to the original standard output; anything a library prints
  // on standard output goes to standard error instead, so it cannot corrupt it.
  const int reply_fd = dup(STDOUT_FILENO);
  dup2(STDERR_FILENO, STDOUT_FILENO);
  std::string reply;
  try {
    if (!read_as(argv[1], argv[2], &reply)) {
      std::fprintf(stderr, "%s: unknown kind '%s' (it reads %s)\n", kProgram, argv[1], kKinds);
      return 2;
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return impulse::kCleanErrorExit;
  }
  return write_all(reply_fd, reply) ? 0 : 1;
}
