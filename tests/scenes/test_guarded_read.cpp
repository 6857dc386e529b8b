// The guarded readers (io/guarded_read.hpp): an untrusted file is read first by
// a fresh process (impulse-file-reader, impulse-msh-reader for meshes, or the program IMPULSE_FILE_READER
// names), a file impulse wrote itself or already read is read once, and the
// reader process's crash becomes the file's error. And the child process
// runner they use (io/child_process.hpp).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "io/child_process.hpp"
#include "io/guarded_read.hpp"
#include "io/install_layout.hpp"
#include "io/shipped_checksums.hpp"
#include "io/weights_file.hpp"

namespace impulse {
namespace {

namespace fs = std::filesystem;

/// A scratch directory, removed at the end, and IMPULSE_FILE_READER restored.
class GuardedRead : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("impulse_guarded_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    unsetenv("IMPULSE_FILE_READER");
    fs::remove_all(dir_);
  }
  /// An executable shell script with `body`, to stand in for the reader.
  fs::path script(const std::string& name, const std::string& body) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << "#!/bin/sh\n" << body << "\n";
    fs::permissions(p, fs::perms::owner_all);
    return p;
  }
  fs::path copy_of_shipped_weights(const std::string& name) {
    const fs::path p = dir_ / name;
    fs::copy_file(fs::path(IMPULSE_ASSETS_DIR) / "weights" / "momentum_gnn_cloth.h5", p,
                  fs::copy_options::overwrite_existing);
    return p;
  }
  static std::string error_of(const fs::path& p) {
    try {
      read_weights(p);
    } catch (const WeightsError& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST_F(GuardedRead, AnUntrustedFileIsReadByTheReaderProgramFirst) {
  const fs::path file = copy_of_shipped_weights("untrusted.h5");
  setenv("IMPULSE_FILE_READER", script("sanitizer_exit.sh", "exit 1").c_str(), 1);
  EXPECT_EQ(error_of(file),
            file.string() + ": the HDF5 library stopped without a result (exit status 1) reading the file; it is corrupt");
  setenv("IMPULSE_FILE_READER", script("segfault.sh", "kill -SEGV $$").c_str(), 1);
  EXPECT_EQ(error_of(file),
            file.string() + ": the HDF5 library crashed (signal 11, Segmentation fault) reading the file; it is corrupt");
}

TEST_F(GuardedRead, AShippedFileListedWithItsSha256IsReadWithoutTheReaderProgramUntilItChanges) {
  const fs::path file = copy_of_shipped_weights("shipped.h5");
  const std::string sum = sha256_of_file(file);
  ASSERT_EQ(sum.size(), 64u);
  std::ofstream(dir_ / "SHA256SUMS") << std::string(64, '0') << "  other.h5\n" << sum << "  shipped.h5\n";
  EXPECT_TRUE(matches_shipped_checksum(file));
  setenv("IMPULSE_FILE_READER", script("fails.sh", "exit 1").c_str(), 1);
  EXPECT_EQ(error_of(file), "") << "listed and unchanged: read here, the failing reader not run";
  // One byte changed (a new file: the process has not read it): checked again, by the failing reader.
  const fs::path changed = copy_of_shipped_weights("changed.h5");
  {
    std::fstream f(changed, std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(-1, std::ios::end);
    f.put('\x5a');
  }
  std::ofstream(dir_ / "SHA256SUMS", std::ios::app) << sum << "  changed.h5\n";
  EXPECT_FALSE(matches_shipped_checksum(changed));
  EXPECT_NE(error_of(changed).find("the HDF5 library stopped without a result"), std::string::npos);
  EXPECT_FALSE(matches_shipped_checksum(dir_ / "unlisted.h5"));
}

TEST_F(GuardedRead, TheShippedWeightsMatchTheirSha256Sums) {
  int listed = 0;
  for (const auto& entry : fs::directory_iterator(fs::path(IMPULSE_ASSETS_DIR) / "weights"))
    if (entry.path().extension() == ".h5") {
      EXPECT_TRUE(matches_shipped_checksum(entry.path()))
          << entry.path() << ": not in assets/weights/SHA256SUMS or changed since "
          << "(update: cd assets/weights && sha256sum *.h5 > SHA256SUMS)";
      ++listed;
    }
  EXPECT_EQ(listed, 4);
}

TEST_F(GuardedRead, AFileReadCleanlyOrWrittenHereIsReadOnce) {
  const fs::path file = copy_of_shipped_weights("checked.h5");
  const fs::path failing = script("fails.sh", "exit 1");
  EXPECT_GT(read_weights(file).latent, 0);  // the real reader program checks it
  setenv("IMPULSE_FILE_READER", failing.c_str(), 1);
  EXPECT_EQ(error_of(file), "") << "a file already read cleanly is not checked again";

  const fs::path written = dir_ / "written.h5";
  write_weights(written, read_weights_in_process(file));
  EXPECT_EQ(error_of(written), "") << "a file this process wrote is not checked";

  // Replaced (new contents, a new modification time): untrusted again.
  copy_of_shipped_weights("checked.h5");
  fs::last_write_time(file, fs::last_write_time(file) + std::chrono::seconds(5));
  EXPECT_NE(error_of(file), "") << "a replaced file is checked again";
}

TEST_F(GuardedRead, TheReadersOwnErrorIsThrownWithItsMessage) {
  const fs::path text = dir_ / "not_hdf5.h5";
  std::ofstream(text) << "plain text";
  const std::string e = error_of(text);
  EXPECT_NE(e.find(text.string()), std::string::npos) << e;
  EXPECT_EQ(e.find("crashed"), std::string::npos) << e;
}

// Meshes go to impulse-msh-reader, the HDF5 files to impulse-file-reader,
// which links no Gmsh (io/install_layout.hpp) and refuses meshes.
TEST_F(GuardedRead, MeshesAndHdf5FilesHaveTheirOwnReaderProgram) {
  const fs::path hdf5 = file_reader_program("weights"), msh = file_reader_program("msh");
  EXPECT_EQ(hdf5.filename(), "impulse-file-reader");
  EXPECT_EQ(msh.filename(), "impulse-msh-reader");
  EXPECT_EQ(file_reader_program("trajectory"), hdf5);
  EXPECT_EQ(file_reader_program("dataset"), hdf5);
  const fs::path mesh = fs::path(IMPULSE_ASSETS_DIR) / "meshes" / "sphere1k.msh";
  ASSERT_TRUE(fs::exists(mesh)) << mesh;
  EXPECT_TRUE(run_child_capturing(msh.string(), {"impulse-msh-reader", "msh", mesh.string()}).succeeded());
  const ChildResult refused = run_child_capturing(hdf5.string(), {"impulse-file-reader", "msh", mesh.string()});
  EXPECT_EQ(refused.end, ChildResult::End::Exited);
  EXPECT_EQ(refused.code, 2) << refused.err;
  EXPECT_NE(refused.err.find("unknown kind 'msh'"), std::string::npos) << refused.err;
  setenv("IMPULSE_FILE_READER", script("any.sh", "exit 0").c_str(), 1);  // one program for every kind
  EXPECT_EQ(file_reader_program("msh"), file_reader_program("weights"));
}

TEST(ChildProcess, CollectsBothStreamsWithoutStallingAndReportsHowItEnded) {
  // 1 MB on each stream, more than a pipe holds: a reader that drained one
  // stream first would wait on a child blocked writing the other.
  const ChildResult r = run_child_capturing(
      "/bin/sh", {"sh", "-c", "head -c 1000000 /dev/zero >&2; head -c 1000000 /dev/zero; echo done; exit 7"});
  EXPECT_EQ(r.end, ChildResult::End::Exited);
  EXPECT_EQ(r.code, 7);
  EXPECT_EQ(r.out.size(), 1000005u);
  EXPECT_EQ(r.err.size(), 1000000u);
  EXPECT_FALSE(r.succeeded());

  const ChildResult killed = run_child_capturing("/bin/sh", {"sh", "-c", "kill -TERM $$"});
  EXPECT_EQ(killed.end, ChildResult::End::Signaled);
  EXPECT_EQ(killed.code, 15);
  EXPECT_EQ(run_child_capturing("/nonexistent/program", {"program"}).end, ChildResult::End::NotStarted);
  EXPECT_TRUE(run_child_capturing("/bin/true", {"true"}).succeeded());
}

}  // namespace
}  // namespace impulse
