// impulse: run scenes with the reference or neural steppers, validate scenes,
// inspect trajectory files. docs/cli.md documents every command.
#include <cstdio>
#include <string>

#include "app/commands.hpp"
#include "io/hdf5_program.hpp"
#include "sim/library_threads.hpp"
#include "sim/warnings.hpp"

int main(int argc, char** argv) {
  using namespace impulse::app;
  impulse::configure_hdf5_for_program();
  impulse::use_single_threaded_blas();  // sim/library_threads.hpp: why
  impulse::stop_idle_blas_threads();
  impulse::set_warning_sink(impulse::stderr_warning_sink());
  CLI::App app{"impulse: deformable-body simulation with implicit-Euler and neural steppers"};
  app.require_subcommand(1);
  app.set_version_flag("--version", std::string(IMPULSE_VERSION));

  RunArgs run;
  add_run_command(app, &run);
  std::string validate_scene, info_file;
  add_validate_command(app, &validate_scene);
  add_info_command(app, &info_file);
  WeightsArgs weights;
  add_weights_command(app, &weights);
  DatasetArgs dataset;
  add_dataset_command(app, &dataset);
  CompareArgs compare;
  add_compare_command(app, &compare);
  RecoverArgs recover;
  add_recover_command(app, &recover);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? kOk : kInvalidInput;
  }
  try {
    if (app.got_subcommand("run")) return run_command(run);
    if (app.got_subcommand("validate")) return validate_command(validate_scene);
    if (app.got_subcommand("info")) return info_command(info_file);
    if (app.got_subcommand("weights")) return weights_command(app, weights);
    if (app.got_subcommand("dataset")) return dataset_command(app, dataset);
    if (app.got_subcommand("compare")) return compare_command(compare);
    if (app.got_subcommand("recover")) return recover_command(recover);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "impulse: internal error: %s\n", e.what());
    return kFailure;
  }
  return kInvalidInput;
}
