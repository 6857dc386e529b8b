// The mesh cache (mesh/mesh_cache.hpp): an entry is read back without the
// mesher, equal to a fresh mesh; a broken entry is a miss and is written again;
// another request is another entry; an MSH file is read by the reader program
// once; a cache that cannot be written costs one warning and still meshes.
#include <cstdlib>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "io/install_layout.hpp"
#include "mesh/mesh_cache.hpp"
#include "mesh/mesh_generation.hpp"
#include "mesh/tet_mesh_io.hpp"
#include "mesh/mesher_module.hpp"
#include "scene_format/scene_spec.hpp"
#include "sim/warnings.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/temp_files.hpp"

namespace impulse::testing {
namespace {

/// Sets an environment variable for the scope of a test.
class ScopedVariable {
 public:
  ScopedVariable(const char* name, const std::string& value) : name_(name) { ::setenv(name, value.c_str(), 1); }
  ~ScopedVariable() { ::unsetenv(name_); }

 private:
  const char* name_;
};

PrimitiveSpec small_box(double resolution = 0.05) {
  PrimitiveSpec box;
  box.kind = "box";
  box.size = Vec3(0.2, 0.1, 0.1);
  box.resolution = resolution;
  return box;
}

std::vector<std::filesystem::path> entries(const std::filesystem::path& dir) {
  std::vector<std::filesystem::path> found;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".mesh") found.push_back(e.path());
  return found;
}

void expect_same(const TetMesh& a, const TetMesh& b) {
  ASSERT_EQ(a.vertices.rows(), b.vertices.rows());
  ASSERT_EQ(a.tets.rows(), b.tets.rows());
  EXPECT_TRUE(a.vertices == b.vertices) << "vertices differ";
  EXPECT_TRUE(a.tets == b.tets) << "tets differ";
}

TEST(MeshCache, AnEntryIsReadBackWithoutTheMesherAndEqualsAFreshMesh) {
  if (mesher_module_loaded()) GTEST_SKIP() << "an earlier test of this process meshed";
  const auto dir = fresh_directory();
  const auto scene = write_file(dir / "box.json", R"({"bodies": [{"type": "solid",
      "mesh": {"primitive": "box", "size": [0.2, 0.1, 0.1], "resolution": 0.05}}]})");
  const ScopedVariable cache("IMPULSE_MESH_CACHE", (dir / "cache").string());
  const CliResult made = run_cli(IMPULSE_BIN, "validate " + scene.string());  // meshes and stores
  ASSERT_EQ(made.code, 0) << made.output;
  ASSERT_EQ(entries(dir / "cache").size(), 1u);

  const PrimitiveSpec spec = *parse_scene_file(scene).bodies.at(0).mesh.primitive;
  const TetMesh read = cached_tet_primitive(spec);
  EXPECT_GT(read.tets.rows(), 10);
  EXPECT_FALSE(mesher_module_loaded()) << "a cached mesh loaded the mesher";
  expect_same(read, generate_tet_primitive(spec));
}

TEST(MeshCache, ABrokenEntryIsAMissAndIsWrittenAgain) {
  const auto dir = fresh_directory();
  const ScopedVariable cache("IMPULSE_MESH_CACHE", dir.string());
  const TetMesh first = cached_tet_primitive(small_box());
  const auto stored = entries(dir);
  ASSERT_EQ(stored.size(), 1u);
  const auto size = std::filesystem::file_size(stored[0]);

  std::filesystem::resize_file(stored[0], size - 10);  // truncated
  expect_same(cached_tet_primitive(small_box()), first);
  EXPECT_EQ(std::filesystem::file_size(stored[0]), size) << "the entry was not written again";

  {
    std::fstream f(stored[0], std::ios::in | std::ios::out | std::ios::binary);
    f.seekp(std::streamoff(size - 40));
    f.put('\x5a');  // a changed byte in the elements
  }
  expect_same(cached_tet_primitive(small_box()), first);
  EXPECT_EQ(entries(dir).size(), 1u);
}

TEST(MeshCache, AnotherRequestIsAnotherEntry) {
  const auto dir = fresh_directory();
  const ScopedVariable cache("IMPULSE_MESH_CACHE", dir.string());
  const TetMesh coarse = cached_tet_primitive(small_box(0.05));
  const TetMesh fine = cached_tet_primitive(small_box(0.03));
  EXPECT_EQ(entries(dir).size(), 2u);
  EXPECT_LT(coarse.vertices.rows(), fine.vertices.rows());
  PrimitiveSpec sheet = small_box();
  sheet.kind = "sheet";
  EXPECT_GT(cached_surface_primitive(sheet).triangles.rows(), 0);
  EXPECT_EQ(entries(dir).size(), 3u);
}

// An MSH file read once is read back from its entry without the reader
// program, until the file changes; a file that does not read is not stored.
// The reader is a script that logs each run and then runs the real one.
TEST(MeshCache, AnMshFileIsReadByTheReaderOnceAndThenFromItsEntryUntilItChanges) {
  const auto dir = fresh_directory();
  const ScopedVariable cache("IMPULSE_MESH_CACHE", (dir / "cache").string());
  const std::filesystem::path real = file_reader_program("msh");
  ASSERT_FALSE(real.empty());
  const auto log = dir / "runs.log";
  const auto logging = write_file(dir / "logging_reader.sh",
                                  "#!/bin/sh\necho run >> '" + log.string() + "'\nexec '" + real.string() + "' \"$@\"\n");
  std::filesystem::permissions(logging, std::filesystem::perms::owner_all);
  const ScopedVariable reader("IMPULSE_FILE_READER", logging.string());
  auto runs = [&] {
    std::ifstream in(log);
    int n = 0;
    for (std::string line; std::getline(in, line);) ++n;
    return n;
  };
  const auto file = write_file(dir / "tet.msh",
                               "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n4\n1 0 0 0\n2 1 0 0\n"
                               "3 0 1 0\n4 0 0 1\n$EndNodes\n$Elements\n1\n1 4 2 0 1 1 3 2 4\n$EndElements\n");
  const TetMesh first = cached_msh_tet_mesh(file);
  ASSERT_EQ(first.tets.rows(), 1);
  EXPECT_EQ(runs(), 1);
  ASSERT_EQ(entries(dir / "cache").size(), 1u);
  expect_same(cached_msh_tet_mesh(file), first);
  EXPECT_EQ(runs(), 1) << "read back from its entry, without the reader";

  write_file(file, "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n5\n1 0 0 0\n2 1 0 0\n"
                   "3 0 1 0\n4 0 0 1\n5 1 1 1\n$EndNodes\n$Elements\n2\n1 4 2 0 1 1 3 2 4\n"
                   "2 4 2 0 1 3 2 4 5\n$EndElements\n");
  EXPECT_EQ(cached_msh_tet_mesh(file).tets.rows(), 2) << "a changed file is read again";
  EXPECT_EQ(runs(), 2);
  EXPECT_EQ(entries(dir / "cache").size(), 2u);

  const auto bad = write_file(dir / "bad.msh", "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1 2\ntruncated");
  EXPECT_THROW(cached_msh_tet_mesh(bad), MeshError);
  EXPECT_THROW(cached_msh_tet_mesh(bad), MeshError);
  EXPECT_EQ(runs(), 4) << "a file that does not read is read, and fails, every time";
  EXPECT_EQ(entries(dir / "cache").size(), 2u);
}

TEST(MeshCache, AnUnwritableCacheWarnsOnceAndStillMeshes) {
  const auto dir = fresh_directory();
  const auto file = write_file(dir / "not_a_directory", "x");
  const ScopedVariable cache("IMPULSE_MESH_CACHE", (file / "meshes").string());
  std::vector<std::string> warnings;
  const WarningSink before = set_warning_sink(
      [&](const std::string& source, const std::string& message) { warnings.push_back(source + ": " + message); });
  EXPECT_GT(cached_tet_primitive(small_box()).tets.rows(), 10);
  EXPECT_GT(cached_tet_primitive(small_box()).tets.rows(), 10);
  set_warning_sink(before);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("not_a_directory"), std::string::npos) << warnings[0];
}

TEST(MeshCache, TheDirectoryFollowsTheEnvironment) {
  {
    const ScopedVariable cache("IMPULSE_MESH_CACHE", "off");
    EXPECT_TRUE(mesh_cache_dir().empty());
  }
  const char* set = std::getenv("IMPULSE_MESH_CACHE");  // tools/test.sh sets it
  const std::string saved = set ? set : "";
  ::unsetenv("IMPULSE_MESH_CACHE");
  {
    const ScopedVariable xdg("XDG_CACHE_HOME", "/somewhere");
    EXPECT_EQ(mesh_cache_dir(), std::filesystem::path("/somewhere/impulse/meshes"));
  }
  if (set) ::setenv("IMPULSE_MESH_CACHE", saved.c_str(), 1);
}

}  // namespace
}  // namespace impulse::testing
