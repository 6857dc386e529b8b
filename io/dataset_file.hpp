#pragma once
// Dataset files (HDF5, docs/file-formats.md): one group per trajectory with its
// rest mesh, material, dt, pins, external force and frames (x, v); the generator
// version, the config and the seed as attributes.
//
// Crash safety: while generating, every finished trajectory is its own small
// HDF5 file in FILE.parts/, written under a temporary name and renamed, so a
// killed run leaves every finished trajectory intact and a half-written one is
// recognisably unfinished (and redone by --resume). The dataset file is
// assembled from the parts at the end (and by `impulse dataset merge`).
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "sim/types.hpp"

namespace impulse {

// The record types the file holds (written by datagen/dataset_generator.cpp).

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

class DatasetError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct DatasetHeader {
  std::string kind;
  std::string generator;
  std::string config;  ///< JSON
  unsigned long seed = 0;
  int total = 0;       ///< trajectories in the config
  std::string shard;   ///< "K/N"
};

/// Writes one trajectory as a part file (atomically: temp file + rename).
void write_trajectory_part(const std::filesystem::path& path, const DatasetTrajectory& t);
/// Assembles parts (any order) into a dataset file, trajectories by index.
void assemble_dataset(const std::filesystem::path& out, const DatasetHeader& header,
                      const std::vector<std::filesystem::path>& parts);
/// Joins dataset files (shards) into one, checking they come from the same config.
void merge_datasets(const std::filesystem::path& out, const std::vector<std::filesystem::path>& inputs);

struct Dataset {
  DatasetHeader header;
  std::vector<DatasetTrajectory> trajectories;
};
/// Reads a dataset file (or, if `path` is a part file, its one trajectory).
Dataset read_dataset(const std::filesystem::path& path);
/// The same read in this process, unguarded (io/guarded_read.hpp): for the
/// file reader program, and for files known good.
Dataset read_dataset_in_process(const std::filesystem::path& path);
/// True when the file is an impulse dataset (format attribute).
bool is_dataset_file(const std::filesystem::path& path);

}  // namespace impulse
