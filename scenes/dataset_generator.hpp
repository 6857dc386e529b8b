#pragma once
// Generates one training trajectory (paper sec. 5.1): a random cuboid
// (affinely deformed, random velocity) or sheet (Bezier-bent, random velocity,
// optionally with star holes), or a pinned sheet released from rest under a
// gravity-like force of random direction and magnitude, simulated with the `ie`
// stepper. Solids may be dropped onto a ground plane (impacts). Trajectory i depends only on the config and (seed, i), so shards and
// resumed runs produce the same arrays as one uninterrupted run.
#include <functional>
#include <optional>

#include <nlohmann/json.hpp>

#include "scenes/dataset_config.hpp"
#include "sim/model.hpp"

namespace impulse {

/// The ground plane y = 0 a trajectory was simulated against (DatasetConfig::ground).
struct DatasetGround {
  double friction = 0, stiffness = 0, thickness = 0;
};

struct DatasetTrajectory {
  int index = 0;
  unsigned long long seed = 0;  ///< the trajectory's own seed (from the config seed and index)
  bool shell = false;
  Positions rest;
  TetList tets;
  TriList triangles;
  Eigen::VectorXd masses;
  double youngs_modulus = 0, poisson_ratio = 0, density = 0, thickness = 0;
  std::vector<int> pins;
  Vec3 gravity = Vec3::Zero();  ///< the external (gravity-like) acceleration
  std::optional<DatasetGround> ground;  ///< set when the body was dropped onto a ground
  double dt = 0;
  std::vector<double> times;
  std::vector<Positions> x, v;
  nlohmann::json sample;        ///< the sampled parameters (provenance)
};

/// Simulates trajectory `index` of the config. `on_step(done, total)` reports progress.
DatasetTrajectory generate_trajectory(const DatasetConfig& config, int index,
                                      const std::function<void(int, int)>& on_step = {});

/// The Model a trajectory was simulated with (rest mesh, material, pins, force, ground, dt).
Model model_of(const DatasetTrajectory& t);

}  // namespace impulse
