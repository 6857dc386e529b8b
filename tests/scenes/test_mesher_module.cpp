// The mesher module (mesh/mesher_module.hpp): a process loads Gmsh only when it
// asks for a mesh, a module that is not impulse's is refused by name, and the
// meshes through the module are Gmsh's.
#include <cstdlib>
#include <string>

#include <gtest/gtest.h>

#include "mesh/mesh_generation.hpp"
#include "mesh/mesher_module.hpp"
#include "mesh/tet_mesh_io.hpp"
#include "tests/support/process_maps.hpp"

namespace impulse::testing {
namespace {

PrimitiveSpec small_box() {
  PrimitiveSpec box;
  box.kind = "box";
  box.size = Vec3(0.2, 0.1, 0.1);
  box.resolution = 0.05;
  return box;
}

TEST(MesherModule, GmshIsLoadedOnlyWhenAMeshIsAskedFor) {
  if (mesher_module_loaded()) GTEST_SKIP() << "an earlier test of this process meshed";
  EXPECT_FALSE(mapped("libgmsh")) << "Gmsh is loaded before any mesh was asked for";
  EXPECT_FALSE(mapped("impulse_mesher.so"));
  const TetMesh m = generate_tet_primitive(small_box());
  EXPECT_GT(m.tets.rows(), 10);
  EXPECT_TRUE(mesher_module_loaded());
  EXPECT_TRUE(mapped("impulse_mesher.so"));
  EXPECT_TRUE(mapped("libgmsh"));
}

TEST(MesherModule, AModuleFromElsewhereIsRefusedByName) {
  if (mesher_module_loaded()) GTEST_SKIP() << "an earlier test of this process loaded the module";
  const char* other = "/lib/x86_64-linux-gnu/libm.so.6";  // loads, but has no impulse_mesher_api
  ASSERT_EQ(::setenv("IMPULSE_MESHER", other, 1), 0);
  try {
    generate_tet_primitive(small_box());
    ADD_FAILURE() << "meshed through " << other;
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find(other), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("another build"), std::string::npos) << e.what();
  }
  ::unsetenv("IMPULSE_MESHER");
  EXPECT_FALSE(mesher_module_loaded());
  EXPECT_GT(generate_tet_primitive(small_box()).tets.rows(), 10) << "the next call finds impulse's module";
}

TEST(MesherModule, MeshErrorsCrossTheModuleWithTheirMessage) {
  PrimitiveSpec sheet = small_box();
  sheet.kind = "sheet";
  try {
    generate_tet_primitive(sheet);
    ADD_FAILURE() << "a sheet was tetrahedralized";
  } catch (const MeshError& e) {
    EXPECT_NE(std::string(e.what()).find("no volume"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace impulse::testing
