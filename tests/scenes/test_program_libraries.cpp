// The programs link HDF5 statically (cmake/Dependencies.cmake, impulse_hdf5):
// neither the program nor the file reader, which every guarded read starts,
// loads Debian's shared HDF5 and, through it, libcurl and libcrypto. A test
// process, linked the same way, holds one HDF5, its own, and it writes and
// reads trajectories.
#include <hdf5.h>

#include <string>

#include <gtest/gtest.h>

#include "tests/support/cli_runner.hpp"
#include "tests/support/process_maps.hpp"

namespace impulse::testing {
namespace {

/// The shared objects the dynamic loader maps for `program` (what ldd prints).
std::string loaded_objects(const std::string& program) {
  const CliResult traced = run_cli("LD_TRACE_LOADED_OBJECTS=1 " + program, "");
  EXPECT_EQ(traced.code, 0) << traced.output;
  EXPECT_NE(traced.output.find("libc.so"), std::string::npos) << "no loader trace:\n" << traced.output;
  return traced.output;
}

TEST(ProgramLibraries, TheProgramAndTheFileReaderLoadNoSharedHdf5NorLibcurlNorLibcrypto) {
  for (const std::string program : {IMPULSE_MAIN_PROGRAM, IMPULSE_FILE_READER_PROGRAM}) {
    const std::string objects = loaded_objects(program);
    for (const char* library : {"libhdf5", "libcurl", "libcrypto", "libssl", "libgnutls"})
      EXPECT_EQ(objects.find(library), std::string::npos) << program << " loads " << library << ":\n" << objects;
    EXPECT_NE(objects.find("libsz"), std::string::npos) << program << " lacks the szip filter HDF5 links:\n" << objects;
  }
}

TEST(ProgramLibraries, ATestProcessUsesItsOwnStaticHdf5) {
  unsigned major = 0, minor = 0, release = 0;
  ASSERT_GE(H5get_libversion(&major, &minor, &release), 0);
  EXPECT_EQ(major, unsigned(H5_VERS_MAJOR));
  EXPECT_EQ(minor, unsigned(H5_VERS_MINOR));
  EXPECT_EQ(release, unsigned(H5_VERS_RELEASE));
  EXPECT_FALSE(mapped("libhdf5")) << "the shared HDF5 is mapped beside the static one";
  EXPECT_FALSE(mapped("libcurl"));
}

}  // namespace
}  // namespace impulse::testing
