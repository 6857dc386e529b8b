#pragma once
// The `impulse` subcommands. Each returns the process exit code.
#include <optional>
#include <string>

#include <CLI/CLI.hpp>

namespace impulse::app {

/// Exit codes (docs/cli.md).
enum ExitCode : int {
  kOk = 0,
  kFailure = 1,        ///< an unexpected internal error
  kInvalidInput = 2,   ///< bad scene, mesh, option or file
  kSimulationFailed = 3,
  kOutputFailed = 4,   ///< an output file could not be written (disk full, size limit, I/O error, removed)
  kInterrupted = 130,  ///< SIGINT (SIGTERM: 143)
};

struct RunArgs {
  std::string scene, stepper, weights, out;
  std::optional<int> steps;
  std::optional<double> duration, dt;
  bool quiet = false, force = false;
};

void add_run_command(CLI::App& app, RunArgs* args);
int run_command(const RunArgs& args);

struct RecoverArgs {
  std::string file;
  bool quiet = false;
};
void add_recover_command(CLI::App& app, RecoverArgs* args);
int recover_command(const RecoverArgs& args);
/// Runs `impulse recover --quiet FILE` as a new process (this process may still
/// hold FILE open in HDF5 after an output fault); true if it recovered the file.
bool recover_in_new_process(const std::string& file);

void add_validate_command(CLI::App& app, std::string* scene);
int validate_command(const std::string& scene);

struct WeightsArgs {
  std::string model, body, out, file;
  int latent = 128, layers = 10;
  unsigned seed = 0;
  double scale = 1.0;
  bool force = false;
};
void add_weights_command(CLI::App& app, WeightsArgs* args);
int weights_command(const CLI::App& app, const WeightsArgs& args);

struct DatasetArgs {
  std::string config, out, shard, merge_out;
  std::vector<std::string> merge_inputs;
  std::optional<int> trajectories;
  std::optional<unsigned long> seed;
  bool resume = false, force = false, quiet = false;
};
void add_dataset_command(CLI::App& app, DatasetArgs* args);
int dataset_command(const CLI::App& app, const DatasetArgs& args);

struct CompareArgs {
  std::string scene, steppers = "ie,momentum-gnn,mgn,mgn-vp", reference = "ie", weights, out;
  std::optional<int> steps;
  int gap_samples = 20;
  double gap_budget = 30;
  int converged_substeps = 0;  ///< 0: chosen by halving
  bool force = false, no_sweep = false, no_converged = false;
};
void add_compare_command(CLI::App& app, CompareArgs* args);
int compare_command(const CompareArgs& args);

void add_info_command(CLI::App& app, std::string* file);
int info_command(const std::string& file);

}  // namespace impulse::app
