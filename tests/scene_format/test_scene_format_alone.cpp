// The scene format on its own: this executable links impulse::scene_format
// and nothing that meshes (no Gmsh, no assimp; cmake/LinkRule.cmake forbids
// them in its closure), and still reads and checks every shipped scene.
#include <gtest/gtest.h>

#include <filesystem>

#include "io/json_reader.hpp"
#include "scene_format/scene_spec.hpp"
#include "scene_format/stepper_options.hpp"

namespace impulse {
namespace {

TEST(SceneFormatAlone, ReadsEveryShippedSceneWithoutTheMesher) {
  int scenes = 0, primitives = 0;
  for (const char* dir : {IMPULSE_SCENES_DIR "/examples", IMPULSE_SCENES_DIR "/paper"})
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
      if (entry.path().extension() != ".json") continue;
      const SceneSpec s = parse_scene_file(entry.path());
      ASSERT_FALSE(s.bodies.empty()) << entry.path();
      for (const auto& b : s.bodies) primitives += b.mesh.primitive.has_value();
      ++scenes;
    }
  EXPECT_GE(scenes, 10);
  EXPECT_GT(primitives, 0) << "some scenes mesh primitives, read here as plain PrimitiveSpecs";
}

TEST(SceneFormatAlone, RefusesABadStepperOptionNamingItsPath) {
  const nlohmann::json scene = {
      {"time", {{"dt", 0.01}, {"steps", 2}}},
      {"bodies", {{{"type", "solid"}, {"mesh", {{"primitive", "box"}, {"size", {0.1, 0.1, 0.1}}, {"resolution", 0.05}}}}}},
      {"steppers", {{"ie-qn", {{"iterations", 0}}}}}};
  try {
    parse_scene(scene, "inline.json");
    FAIL() << "iterations 0 was accepted";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("steppers.ie-qn.iterations: expected an integer in [1, 100000], got 0"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace impulse
