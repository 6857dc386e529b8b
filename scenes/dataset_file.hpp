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
#include <string>
#include <vector>

#include "scenes/dataset_generator.hpp"

namespace impulse {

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
/// True when the file is an impulse dataset (format attribute).
bool is_dataset_file(const std::filesystem::path& path);

}  // namespace impulse
