// `impulse dataset CONFIG --out FILE.h5 ...` generates a training dataset with
// the reference stepper; `impulse dataset merge` joins shards.
#include <chrono>
#include <cstdio>
#include <unistd.h>

#include "app/commands.hpp"
#include "datagen/dataset_generator.hpp"
#include "io/dataset_file.hpp"
#include "io/json_reader.hpp"
#include "io/output_error.hpp"

namespace impulse::app {
namespace {

int invalid(const std::string& m) {
  std::fprintf(stderr, "impulse dataset: %s\n", m.c_str());
  return kInvalidInput;
}

/// Exit 4 (docs/cli.md): the files finished before the fault are kept.
int output_failed(const OutputError& e, const std::string& kept) {
  std::fprintf(stderr, "impulse dataset: output failed: %s; %s\n", e.what(), kept.c_str());
  return kOutputFailed;
}

std::string part_name(int i) {
  char buf[32];
  std::snprintf(buf, sizeof(buf), "%06d.h5", i);
  return buf;
}

}  // namespace

void add_dataset_command(CLI::App& app, DatasetArgs* a) {
  CLI::App* d = app.add_subcommand("dataset", "Generate a training dataset (or merge shards)");
  d->add_option("config", a->config, "Dataset config (JSON), e.g. scenes/datasets/solid.json");
  d->add_option("--out", a->out, "Output dataset file (.h5)");
  d->add_option("--trajectories", a->trajectories, "Number of trajectories (overrides the config)");
  d->add_option("--seed", a->seed, "Seed (overrides the config)");
  d->add_option("--shard", a->shard, "K/N: make shard K (0-based) of N: trajectories i with i % N == K");
  d->add_flag("--resume", a->resume, "Continue an interrupted run (finished trajectories are kept)");
  d->add_flag("--force", a->force, "Overwrite an existing output and discard an interrupted run");
  d->add_flag("--quiet", a->quiet, "No progress output");
  CLI::App* m = d->add_subcommand("merge", "Join dataset shards into one file");
  m->add_option("--out", a->merge_out, "Merged dataset file")->required();
  m->add_option("inputs", a->merge_inputs, "Shard files")->required();
  m->add_flag("--force", a->force, "Overwrite an existing output");
}

int dataset_command(const CLI::App& app, const DatasetArgs& a) {
  const CLI::App* d = app.get_subcommand("dataset");
  if (d->got_subcommand("merge")) {
    if (std::filesystem::exists(a.merge_out) && !a.force)
      return invalid(a.merge_out + " exists; pass --force to overwrite it");
    try {
      std::vector<std::filesystem::path> in(a.merge_inputs.begin(), a.merge_inputs.end());
      merge_datasets(a.merge_out, in);
    } catch (const OutputError& e) {
      return output_failed(e, "nothing was written");
    } catch (const std::exception& e) {
      return invalid(e.what());
    }
    std::printf("merged %zu files into %s\n", a.merge_inputs.size(), a.merge_out.c_str());
    return kOk;
  }
  if (a.config.empty() || a.out.empty()) return invalid("give a CONFIG and --out FILE.h5 (or use `dataset merge`)");
  DatasetConfig config;
  try {
    config = read_dataset_config(a.config);
  } catch (const SceneError& e) {
    return invalid(e.what());
  }
  if (a.trajectories) {
    if (*a.trajectories < 1) return invalid("--trajectories must be at least 1");
    config.trajectories = *a.trajectories;
  }
  if (a.seed) config.seed = *a.seed;
  int shard = 0, shards = 1;
  if (!a.shard.empty()) {
    if (std::sscanf(a.shard.c_str(), "%d/%d", &shard, &shards) != 2 || shards < 1 || shard < 0 || shard >= shards)
      return invalid("--shard must be K/N with 0 <= K < N, got '" + a.shard + "'");
  }
  const std::filesystem::path out = a.out, parts = a.out + ".parts";
  std::error_code ec;
  if (a.force) {
    std::filesystem::remove(out, ec);
    std::filesystem::remove_all(parts, ec);
  }
  if (std::filesystem::exists(out) && !a.force)
    return invalid(out.string() + " exists; pass --force to overwrite it");
  if (std::filesystem::exists(parts) && !a.resume)
    return invalid("an interrupted run left " + parts.string() + "; pass --resume to continue it or --force to start over");
  std::filesystem::create_directories(parts, ec);
  if (ec) return output_failed(OutputError(parts, "creating the parts directory", ec.message()), "nothing was written");

  std::vector<int> indices;
  for (int i = shard; i < config.trajectories; i += shards) indices.push_back(i);
  const bool tty = isatty(fileno(stderr)) && !a.quiet;
  const auto start = std::chrono::steady_clock::now();
  long frames = 0, min_v = std::numeric_limits<long>::max(), max_v = 0;
  int reused = 0;
  std::vector<std::filesystem::path> part_files;
  for (size_t k = 0; k < indices.size(); ++k) {
    const int i = indices[k];
    const std::filesystem::path part = parts / part_name(i);
    std::filesystem::remove(part.string() + ".tmp", ec);  // a half-written trajectory: redo it
    DatasetTrajectory t;
    bool have = false;
    if (std::filesystem::exists(part)) {
      try {
        t = read_dataset(part).trajectories.at(0);
        have = t.index == i;
        reused += have;
      } catch (const std::exception&) {
        have = false;
      }
    }
    if (!have) {
      try {
        t = generate_trajectory(config, i, [&](int n, int total) {
          if (tty && (n % 10 == 0 || n == total))
            std::fprintf(stderr, "\rtrajectory %zu/%zu (index %d): step %d/%d   ", k + 1, indices.size(), i, n, total);
        });
      } catch (const std::exception& e) {
        std::fprintf(stderr, "\nimpulse dataset: trajectory %d failed: %s\n", i, e.what());
        return kSimulationFailed;
      }
      try {
        write_trajectory_part(part, t);
      } catch (const OutputError& e) {
        if (tty) std::fprintf(stderr, "\n");
        return output_failed(e, std::to_string(k) + " finished trajectories are kept in " + parts.string() +
                                    "; free space and run the same command with --resume");
      }
    }
    part_files.push_back(part);
    frames += long(t.times.size());
    min_v = std::min<long>(min_v, t.rest.rows());
    max_v = std::max<long>(max_v, t.rest.rows());
    if (!a.quiet && !tty)
      std::fprintf(stderr, "trajectory %zu/%zu (index %d): %ld vertices, %zu frames%s\n", k + 1, indices.size(), i,
                   long(t.rest.rows()), t.times.size(), have ? " (kept from the interrupted run)" : "");
  }
  if (tty) std::fprintf(stderr, "\n");
  DatasetHeader header{config.kind, IMPULSE_VERSION, config.source.dump(), config.seed, config.trajectories,
                       std::to_string(shard) + "/" + std::to_string(shards)};
  try {
    assemble_dataset(out, header, part_files);
  } catch (const OutputError& e) {
    return output_failed(e, "all " + std::to_string(part_files.size()) + " trajectories are kept in " + parts.string() +
                                "; free space and run the same command with --resume");
  } catch (const std::exception& e) {
    return invalid(std::string("assembling the dataset failed: ") + e.what());
  }
  std::filesystem::remove_all(parts, ec);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("dataset %s: %s, %zu trajectories (shard %d/%d, %d kept from an interrupted run), %ld frames, "
              "%ld to %ld vertices, %.1f s (%.1f frames/s)\n",
              out.c_str(), config.kind.c_str(), indices.size(), shard, shards, reused, frames, min_v, max_v, wall,
              frames / std::max(wall, 1e-9));
  return kOk;
}

}  // namespace impulse::app
