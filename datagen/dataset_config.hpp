#pragma once
// Dataset-generation configs (scenes/datasets/*.json, docs/datasets.md): what
// random bodies to simulate with the reference stepper, and how to record them.
#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "sim/types.hpp"

namespace impulse {

/// A closed interval sampled uniformly (or log-uniformly for stiffness).
struct Interval {
  double lo = 0.0, hi = 0.0;
};

/// An optional ground (the plane y = 0, penalty contact and friction as in
/// scenes, docs/scene-format.md) that solids are dropped onto, so the data
/// holds impacts: compressed states whose momentum step has contact resolved.
struct GroundConfig {
  bool enabled = false;
  Interval drop_height;              ///< gap between the body's lowest vertex and the ground (m)
  Interval friction;                 ///< Coulomb coefficient, uniform
  double stiffness = 1e6;            ///< contact kappa (1/s^2), as "contact.stiffness" in scenes
  double thickness = 0.005;          ///< contact d_hat (m)
};

struct DatasetConfig {
  std::string kind;          ///< "solid" (cuboids), "cloth" (sheets), "pinned_cloth"
  int trajectories = 1;
  unsigned long seed = 0;
  double dt = 1.0 / 30.0;
  int steps = 60;            ///< IE steps per trajectory
  int record_every = 1;      ///< record every k-th state (frame 0 is the initial state)
  // Geometry.
  Interval size_x, size_y, size_z;  ///< cuboid edges (m); sheets use x and z
  Interval resolution;              ///< target edge length (m)
  double hole_probability = 0.0;    ///< cloth: chance of five star holes
  double rest_jitter = 0.0;         ///< solids: rest vertices moved by up to this fraction of their mean edge (rest_mesh_jitter.hpp)
  double rest_jitter_min_quality = 0.03;  ///< ... keeping every tet's mean-ratio quality at least this
  // Material (E log-uniform).
  Interval youngs_modulus, poisson_ratio, density, thickness;
  // Initial state.
  double affine_amplitude = 0.0;    ///< solids: A = I + U(-a, a)^{3x3}
  double bend_amplitude = 0.0;      ///< cloth: Bezier bend height, as a fraction of the sheet size
  double twist_angle = 0.0;         ///< solids: twist about the box's longest axis, U(-a, a) rad over its length
  double bend_angle = 0.0;          ///< solids: bend along the longest axis towards another, U(-a, a) rad over its length
  double max_speed = 0.0;           ///< |v| ~ U(0, max) in a random direction (m/s)
  double max_spin = 0.0;            ///< |w| ~ U(0, max) about a random axis (rad/s)
  // Pinned cloth.
  std::string pin_placement = "vertices";  ///< "vertices": pin_count random ones; "edge": a side's
  Interval pin_count;               ///< number of pinned vertices, uniform integer ("vertices")
  Interval pin_edge_fraction;       ///< "edge": the pinned part of a random side, centred (fraction of its length)
  Interval force_magnitude;         ///< gravity-like acceleration |g| ~ U (m/s^2), random direction
  Vec3 gravity = Vec3::Zero();      ///< solids and free cloth
  GroundConfig ground;              ///< solids: drop onto a ground plane
  double ie_tolerance = 1e-6;
  nlohmann::json source;            ///< the config as read
};

/// Parses and validates; errors (SceneError) name the file and JSON path.
DatasetConfig parse_dataset_config(const nlohmann::json& json, const std::filesystem::path& file);
DatasetConfig read_dataset_config(const std::filesystem::path& file);

}  // namespace impulse
