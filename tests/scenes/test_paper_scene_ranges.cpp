// Every paper scene is inside the trained ranges of every shipped network
// (docs/design.md, "The network steppers"; issue 20): no scene sets
// allow_out_of_range, and each network stepper, built with the scene's own
// options and the shipped weights, accepts the scene's model (prepare() throws,
// naming the quantity and by how much, when it is outside).
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "scenes/scene_builder.hpp"
#include "scenes/stepper_factory.hpp"

namespace impulse {
namespace {

const char* const kNetworkSteppers[] = {"momentum-gnn", "mgn", "mgn-vp"};

TEST(PaperSceneRanges, EveryPaperSceneIsInsideEveryShippedNetworksTrainedRanges) {
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator(IMPULSE_PAPER_SCENES_DIR)) {
    if (entry.path().extension() != ".json") continue;
    const BuiltScene scene = load_scene(entry.path());
    for (const std::string name : kNetworkSteppers) {
      SCOPED_TRACE(entry.path().filename().string() + ", " + name);
      const auto options = scene_stepper_options(scene.spec.stepper_options, scene.model, name);
      EXPECT_FALSE(options.value("allow_out_of_range", false));
      const auto stepper = make_stepper(name, options, "steppers." + name);
      EXPECT_NO_THROW(stepper->prepare(scene.model));
      ++checked;
    }
  }
  EXPECT_GE(checked, 7 * 3);  // the seven paper scenes, three networks each
}

}  // namespace
}  // namespace impulse
