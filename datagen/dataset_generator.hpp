#pragma once
// Generates one training trajectory (paper sec. 5.1): a random cuboid
// (affinely deformed, random velocity) or sheet (Bezier-bent, random velocity,
// optionally with star holes), or a pinned sheet released from rest under a
// gravity-like force of random direction and magnitude, simulated with the `ie`
// stepper. Solids may be dropped onto a ground plane (impacts). Trajectory i depends only on the config and (seed, i), so shards and
// resumed runs produce the same arrays as one uninterrupted run.
#include <functional>

#include "datagen/dataset_config.hpp"
#include "io/dataset_file.hpp"
#include "sim/model.hpp"

namespace impulse {

/// Simulates trajectory `index` of the config. `on_step(done, total)` reports progress.
DatasetTrajectory generate_trajectory(const DatasetConfig& config, int index,
                                      const std::function<void(int, int)>& on_step = {});

/// The Model a trajectory was simulated with (rest mesh, material, pins, force, ground, dt).
Model model_of(const DatasetTrajectory& t);

}  // namespace impulse
