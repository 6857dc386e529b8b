// Trajectory files: written frame by frame, read back intact; the XDMF sidecar
// references datasets that exist.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <regex>

#include <gtest/gtest.h>

#include "io/hdf5_util.hpp"
#include "io/output_error.hpp"
#include "io/trajectory_file.hpp"
#include "io/xdmf_writer.hpp"
#include "tests/support/temp_files.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

TEST(TrajectoryFile, FramesAndDiagnosticsRoundTrip) {
  const auto dir = fresh_directory();
  const Model model = cube_model(1, 0.1, {}, 0.01, Vec3::Zero());
  TrajectoryMetadata meta{"{\"a\":1}", "x.json", "ie", "{}", 0.01};
  {
    TrajectoryWriter w(dir / "t.h5", model, meta, {"step", "t"});
    State s = model.rest_state();
    for (int f = 0; f < 5; ++f) {
      s.t = 0.01 * f;
      s.x.array() += 0.001;
      s.v.setConstant(f);
      w.append_frame(f, s);
      w.append_diagnostics({double(f), s.t});
    }
  }
  const Trajectory t = read_trajectory(dir / "t.h5");
  ASSERT_EQ(t.positions.size(), 5u);
  EXPECT_EQ(t.steps[4], 4);
  EXPECT_DOUBLE_EQ(t.times[3], 0.03);
  EXPECT_NEAR((t.positions[4] - (model.rest_positions().array() + 0.005).matrix()).norm(), 0, 1e-12);
  EXPECT_EQ(t.velocities[2](0, 0), 2.0);
  EXPECT_EQ(t.attributes.at("scene_json"), "{\"a\":1}");
  EXPECT_EQ(t.tets.rows(), model.bodies()[0].tets.rows());
  EXPECT_EQ(t.diagnostics.at("t").size(), 5u);
  EXPECT_DOUBLE_EQ(t.diagnostics.at("t")[3], 0.03);
  EXPECT_EQ(t.diagnostics.at("step")[4], 4.0);
  EXPECT_EQ(t.attributes.at("format_version"), "2");
}

// Format version 2 stores the diagnostics as one (rows, columns) dataset; a
// version 1 file, one dataset per column, still reads the same. The version 1
// file is the version 2 one rewritten in place the old way.
TEST(TrajectoryFile, DiagnosticsAreOneTableAndAVersion1FileWithAColumnPerDatasetReadsTheSame) {
  const auto dir = fresh_directory();
  const Model model = cube_model(1, 0.1, {}, 0.01, Vec3::Zero());
  const std::vector<std::string> columns{"step", "t", "kinetic"};
  {
    TrajectoryWriter w(dir / "t.h5", model, {}, columns);
    State s = model.rest_state();
    for (int f = 0; f < 40; ++f) {  // more rows than a chunk holds
      s.t = 0.01 * f;
      w.append_frame(f, s);
      w.append_diagnostics({double(f), s.t, 0.5 * f * f});
    }
  }
  std::vector<double> values;
  std::vector<hsize_t> dims;
  {
    h5::QuietErrors quiet;
    const hid_t f = H5Fopen((dir / "t.h5").c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    EXPECT_EQ(h5::read_int_attribute(f, "format_version"), 2);
    h5::read_doubles(f, "diagnostics/values", &values, &dims);
    ASSERT_EQ(dims, (std::vector<hsize_t>{40, 3}));
    const hid_t diag = H5Gopen2(f, "diagnostics", H5P_DEFAULT);
    ASSERT_GE(H5Ldelete(diag, "values", H5P_DEFAULT), 0);
    for (size_t c = 0; c < columns.size(); ++c) {
      std::vector<double> column;
      for (size_t r = 0; r < 40; ++r) column.push_back(values[r * 3 + c]);
      h5::write_dataset(diag, columns[c], H5T_IEEE_F64LE, {column.size()}, column.data());
    }
    H5Gclose(diag);
    H5Adelete(f, "format_version");
    h5::write_int_attribute(f, "format_version", 1);
    H5Fclose(f);
  }
  const Trajectory t = read_trajectory(dir / "t.h5");
  EXPECT_EQ(t.attributes.at("format_version"), "1");
  ASSERT_EQ(t.diagnostic_columns, columns);
  ASSERT_EQ(t.diagnostics.at("kinetic").size(), 40u);
  for (size_t r = 0; r < 40; ++r) {
    EXPECT_EQ(t.diagnostics.at("step")[r], double(r));
    EXPECT_EQ(t.diagnostics.at("kinetic")[r], 0.5 * double(r * r));
    EXPECT_EQ(t.diagnostics.at("t")[r], values[r * 3 + 1]);
  }
}

TEST(TrajectoryFile, NotATrajectoryIsAClearError) {
  const auto dir = fresh_directory();
  write_file(dir / "junk.h5", "this is not HDF5");
  EXPECT_THROW(read_trajectory(dir / "junk.h5"), TrajectoryError);
  try {
    read_trajectory(dir / "missing.h5");
    FAIL();
  } catch (const TrajectoryError& e) {
    EXPECT_NE(std::string(e.what()).find("missing.h5: no such file"), std::string::npos);
  }
}

TEST(TrajectoryFile, XdmfReferencesDatasetsThatExist) {
  const auto dir = fresh_directory();
  const Model model = cube_model(1, 0.1, {}, 0.01, Vec3::Zero());
  {
    TrajectoryWriter w(dir / "trajectory.h5", model, {}, {"step"});
    State s = model.rest_state();
    w.append_frame(0, s);
    w.append_frame(1, s);
  }
  write_xdmf(dir / "trajectory.xdmf", "trajectory.h5",
             {model.vertex_count(), long(model.bodies()[0].tets.rows()), 0}, {0.0, 0.01});
  const std::string xml = read_text(dir / "trajectory.xdmf");
  std::regex ref("trajectory\\.h5:(/[A-Za-z_/]+)");
  int refs = 0;
  h5::QuietErrors quiet;
  hid_t f = H5Fopen((dir / "trajectory.h5").c_str(), H5F_ACC_RDONLY | H5F_ACC_SWMR_READ, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  for (auto it = std::sregex_iterator(xml.begin(), xml.end(), ref); it != std::sregex_iterator(); ++it) {
    EXPECT_TRUE(h5::exists(f, (*it)[1].str())) << (*it)[1].str();
    ++refs;
  }
  H5Fclose(f);
  EXPECT_GE(refs, 6);  // topology + positions + velocities, two frames
  EXPECT_NE(xml.find("<Time Value=\"0.01\"/>"), std::string::npos);
}

size_t count(const std::string& text, const std::string& what) {
  size_t n = 0;
  for (size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// In a child under a 6,000-byte file-size limit (SIGXFSZ ignored, so writes fail
// with EFBIG), frames are appended until one fails: the file must still end with
// the closing tags and list exactly the frames appended before the failure.
TEST(XdmfSidecar, AFailedAppendLeavesAValidFileListingTheFramesBefore) {
  const auto dir = fresh_directory();
  const auto path = dir / "trajectory.xdmf";
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{6000, 6000};
    setrlimit(RLIMIT_FSIZE, &limit);
    XdmfSidecar sidecar(path, "trajectory.h5", {8, 5, 0});
    for (int f = 0; f < 200; ++f) {
      try {
        sidecar.append(0.01 * f);
      } catch (const OutputError& e) {
        const bool named = std::string(e.what()).find("File too large") != std::string::npos;
        _exit(named ? f : 255);
      }
    }
    _exit(254);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  const int appended = WEXITSTATUS(status);
  ASSERT_GT(appended, 0);
  ASSERT_LT(appended, 200);
  const std::string xml = read_text(path);
  EXPECT_EQ(xml.substr(xml.size() - 8), "</Xdmf>\n");
  EXPECT_EQ(count(xml, "<Time Value="), size_t(appended));
  EXPECT_EQ(count(xml, "<Xdmf "), 1u);
  EXPECT_NE(xml.find("Name=\"frame_" + std::to_string(appended - 1) + "\""), std::string::npos);
  EXPECT_EQ(xml.find("Name=\"frame_" + std::to_string(appended) + "\""), std::string::npos);
}

TEST(XdmfSidecar, FinishRewritesTheFramesWithTheFinalRowCount) {
  const auto dir = fresh_directory();
  XdmfSidecar sidecar(dir / "trajectory.xdmf", "trajectory.h5", {8, 5, 0});
  for (int f = 0; f < 3; ++f) sidecar.append(0.5 * f);
  EXPECT_NE(read_text(dir / "trajectory.xdmf").find("Dimensions=\"1 8 3\""), std::string::npos);
  ASSERT_TRUE(sidecar.finish());
  const std::string xml = read_text(dir / "trajectory.xdmf");
  EXPECT_EQ(xml.find("Dimensions=\"1 8 3\""), std::string::npos);
  EXPECT_EQ(count(xml, "Dimensions=\"3 8 3\""), 6u);  // positions and velocities of three frames
  EXPECT_EQ(count(xml, "<Time Value="), 3u);
}

}  // namespace
}  // namespace impulse::testing
