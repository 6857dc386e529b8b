// `impulse run SCENE`: simulate a scene with one stepper and record the run.
#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <numeric>

#include "app/commands.hpp"
#include "app/process_times.hpp"
#include "app/progress.hpp"
#include "io/json_reader.hpp"
#include "io/output_error.hpp"
#include "neural/matrix_product.hpp"
#include "scenes/recorder.hpp"
#include "scenes/scene_builder.hpp"
#include "scenes/stepper_factory.hpp"
#include "sim/momentum_drift.hpp"

namespace impulse::app {
namespace {

std::atomic<int> g_signal{0};
extern "C" void on_signal(int sig) { g_signal.store(sig); }

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
  return v[v.size() / 2];
}

int invalid(const std::string& message) {
  std::fprintf(stderr, "impulse run: %s\n", message.c_str());
  return kInvalidInput;
}

/// "3, 4, 17" (the first ten, then "and N more").
std::string list_steps(const std::vector<long>& steps) {
  std::string out;
  for (size_t k = 0; k < steps.size() && k < 10; ++k) out += (k ? ", " : "") + std::to_string(steps[k]);
  if (steps.size() > 10) out += " and " + std::to_string(steps.size() - 10) + " more";
  return out;
}

void print_summary(long steps, const std::vector<double>& ms, const std::vector<int>& iterations,
                   const std::vector<long>& unconverged_steps, const MomentumDrift& drift, const Recorder& rec) {
  const size_t unconverged = unconverged_steps.size();
  const double total_iterations = std::accumulate(iterations.begin(), iterations.end(), 0.0);
  std::printf("steps               %ld\n", steps);
  std::printf("median ms/step      %.3f\n", median(ms));
  std::printf("iterations/step     %.2f (mean)%s\n", steps ? total_iterations / steps : 0.0,
              unconverged ? (", " + std::to_string(unconverged) + " steps did not converge").c_str()
                          : "");
  if (drift.applicable) {
    std::printf("linear momentum drift   %.3e kg m/s (%.3e of M R/dt)\n", drift.max_linear_abs,
                drift.max_linear_rel());
    std::printf("angular momentum drift  %.3e kg m^2/s (%.3e of M R^2/dt)\n", drift.max_angular_abs,
                drift.max_angular_rel());
  } else {
    std::printf("momentum drift      n/a (pins or contact exchange momentum with the bodies)\n");
  }
  std::printf("frames written      %ld to %s\n", rec.frames(), rec.directory().c_str());
  if (unconverged)
    std::fprintf(stderr, "impulse run: warning: the solver stopped at its iteration cap without converging at "
                 "step%s %s (diagnostics.csv: converged = 0)\n", unconverged > 1 ? "s" : "",
                 list_steps(unconverged_steps).c_str());
}

/// Adds a step's network phase times to *sum (layer times left out).
void add_phases(const NeuralPhaseTimes& t, NeuralPhaseTimes* sum) {
  sum->momentum_step_ms += t.momentum_step_ms;
  sum->features_ms += t.features_ms;
  sum->matmul_ms += t.matmul_ms;
  sum->pointwise_ms += t.pointwise_ms;
  sum->gather_scatter_ms += t.gather_scatter_ms;
  sum->impulse_ms += t.impulse_ms;
  sum->contact_ms += t.contact_ms;
  sum->refine_ms += t.refine_ms;
  sum->line_search_ms += t.line_search_ms;
  sum->projection_ms += t.projection_ms;
}

/// For the network steppers: the mean ms per step of each phase (StepStats::neural).
void print_phases(long steps, const NeuralPhaseTimes& sum) {
  // Every phase is zero only for a stepper that has none (ie, ie-qn); a
  // network stepper whose network skipped every pass still shows its phases.
  const bool any = sum.momentum_step_ms > 0.0 || sum.features_ms > 0.0 || sum.network_ms() > 0.0 ||
                   sum.projection_ms > 0.0;
  if (steps <= 0 || !any) return;
  const double n = double(steps);
  std::printf("network step phases ms/step (mean): momentum step %.2f, features %.2f, network %.2f "
              "(matmul %.2f, pointwise %.2f, gather/scatter %.2f), impulses %.2f, line search %.2f, contact %.2f, "
              "refine %.2f, velocities %.2f\n",
              sum.momentum_step_ms / n, sum.features_ms / n, sum.network_ms() / n, sum.matmul_ms / n,
              sum.pointwise_ms / n, sum.gather_scatter_ms / n, sum.impulse_ms / n, sum.line_search_ms / n,
              sum.contact_ms / n, sum.refine_ms / n, sum.projection_ms / n);
}

/// The one line of an output fault (exit 4): the file, frame and reason, and
/// what is kept. A trajectory the fault left open for writing is recovered
/// (io/trajectory_recovery.hpp) in a new process, or named for `impulse recover`.
int output_failed(const OutputError& e, Recorder& rec) {
  try {
    rec.finish();
  } catch (const OutputError&) {
  }
  std::string kept;
  std::error_code ec;
  if (!std::filesystem::exists(rec.trajectory_path(), ec)) {
    kept = "nothing is kept: " + rec.trajectory_path().string() + " no longer exists";
  } else {
    char buf[256];
    std::snprintf(buf, sizeof(buf), "kept: %ld frames (t = 0 .. %g s) in trajectory.h5 and trajectory.xdmf, "
                  "diagnostics.csv to step %ld", rec.frames(), rec.last_frame_time(), rec.last_diagnostics_step());
    kept = buf;
    if (rec.trajectory_needs_recovery() && !recover_in_new_process(rec.trajectory_path().string()))
      kept += "; run `impulse recover " + rec.trajectory_path().string() + "` for readers other than impulse";
  }
  std::fprintf(stderr, "impulse run: output failed: %s; %s\n", e.what(), kept.c_str());
  return kOutputFailed;
}

}  // namespace

void add_run_command(CLI::App& app, RunArgs* a) {
  CLI::App* run = app.add_subcommand("run", "Simulate a scene and write trajectory.h5, "
                                            "trajectory.xdmf and diagnostics.csv");
  run->add_option("scene", a->scene, "Scene file (JSON)")->required();
  run->add_option("--stepper", a->stepper, "Stepper (default: the scene's steppers.default)");
  run->add_option("--weights", a->weights, "Weights file for a neural stepper");
  auto* steps = run->add_option("--steps", a->steps, "Number of steps (overrides the scene)");
  run->add_option("--duration", a->duration, "Simulated time in s (overrides the scene)")->excludes(steps);
  run->add_option("--dt", a->dt, "Time step in s (overrides the scene)");
  run->add_option("--out", a->out, "Output directory (default: the scene's output.directory, "
                                   "else out/<scene name>)");
  run->add_flag("--quiet", a->quiet, "No progress bar");
  run->add_flag("--force", a->force, "Overwrite an existing trajectory in the output directory");
}

int run_command(const RunArgs& a) {
  SceneSpec spec;
  try {
    spec = parse_scene_file(a.scene);
  } catch (const SceneError& e) {
    return invalid(e.what());
  }
  if (a.dt) {
    if (!(*a.dt > 0)) return invalid("--dt must be positive");
    const double duration = spec.steps * spec.dt;
    spec.dt = *a.dt;
    spec.steps = std::max(1, int(std::lround(duration / spec.dt)));
  }
  if (a.steps) {
    if (*a.steps < 1) return invalid("--steps must be at least 1");
    spec.steps = *a.steps;
  }
  if (a.duration) {
    if (!(*a.duration > 0)) return invalid("--duration must be positive");
    spec.steps = std::max(1, int(std::lround(*a.duration / spec.dt)));
  }
  const std::string stepper_name = a.stepper.empty() ? spec.default_stepper : a.stepper;
  if (!a.weights.empty() && stepper_name == "ie") return invalid("--weights: the ie stepper takes no weights");
  if (is_network_stepper(stepper_name)) start_matrix_kernel_setup();  // on the other core, while the scene builds
  BuiltScene scene;
  try {
    scene = build_scene(spec);
  } catch (const SceneError& e) {
    return invalid(e.what());
  } catch (const std::invalid_argument& e) {
    return invalid(spec.file.string() + ": " + e.what());
  }
  const nlohmann::json options = scene_stepper_options(spec.stepper_options, scene.model, stepper_name, a.weights);
  std::unique_ptr<Stepper> stepper;
  try {
    stepper = make_stepper(stepper_name, options, "steppers." + stepper_name);
  } catch (const std::invalid_argument& e) {
    return invalid(e.what());
  }

  const std::filesystem::path dir =
      !a.out.empty() ? std::filesystem::path(a.out)
      : !spec.output.directory.empty() ? std::filesystem::path(spec.output.directory)
                                       : std::filesystem::path("out") / spec.name;
  std::error_code ec;
  if (std::filesystem::exists(dir / "trajectory.h5", ec) && !a.force)
    return invalid((dir / "trajectory.h5").string() +
                   " exists; pass --force to overwrite it or --out to choose another directory");

  try {
    stepper->prepare(scene.model);
  } catch (const std::invalid_argument& e) {
    return invalid(stepper_name + ": " + e.what());
  }

  std::unique_ptr<Recorder> rec;
  try {
    rec = std::make_unique<Recorder>(dir, scene, stepper_name, options);
  } catch (const OutputError& e) {
    std::fprintf(stderr, "impulse run: output failed: %s; nothing was simulated\n", e.what());
    return kOutputFailed;
  }
  g_signal = 0;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);

  const Model& model = scene.model;
  State state = scene.initial, next;
  const bool exchanges = !model.pin_groups().empty() || model.contact() != nullptr;
  MomentumDriftTracker drift(model, state, exchanges);
  try {
    rec->record(0, state, StepStats{});
  } catch (const OutputError& e) {
    return output_failed(e, *rec);
  }
  if (!a.quiet)
    std::fprintf(stderr, "%s: %d vertices, %d steps of %g s with %s -> %s\n", spec.name.c_str(),
                 model.vertex_count(), spec.steps, spec.dt, stepper_name.c_str(), dir.c_str());
  Progress progress(spec.steps, a.quiet);
  std::vector<double> ms;
  std::vector<int> iterations;
  std::vector<long> unconverged;
  NeuralPhaseTimes phases;
  RunTimes times;
  times.first_step = times.second_step = process_times_now();
  for (long n = 1; n <= spec.steps; ++n) {
    try {
      stepper->step(model, state, &next);
    } catch (const std::exception& e) {
      progress.finish();
      try {
        rec->finish();
      } catch (const OutputError& fault) {
        return output_failed(fault, *rec);
      }
      std::fprintf(stderr, "impulse run: simulation failed at step %ld (t = %g s): %s\n", n,
                   state.t, e.what());
      std::fprintf(stderr, "impulse run: %ld frames before the failure are in %s\n", rec->frames(),
                   dir.c_str());
      return kSimulationFailed;
    }
    std::swap(state, next);
    const StepStats& st = stepper->last_stats();
    ms.push_back(st.total_ms);
    iterations.push_back(st.iterations);
    add_phases(st.neural, &phases);
    if (!st.converged) unconverged.push_back(n);
    drift.add(state);
    try {
      rec->record(n, state, st);
    } catch (const OutputError& e) {
      progress.finish();
      return output_failed(e, *rec);
    }
    progress.update(n);
    if (n == 1) times.second_step = process_times_now();
    if (const int sig = g_signal.load()) {
      progress.finish();
      try {
        rec->finish();
      } catch (const OutputError& e) {
        return output_failed(e, *rec);
      }
      std::fprintf(stderr, "impulse run: interrupted by %s after step %ld; %ld frames saved in %s\n",
                   sig == SIGINT ? "SIGINT" : "SIGTERM", n, rec->frames(), dir.c_str());
      return sig == SIGINT ? kInterrupted : 128 + SIGTERM;
    }
  }
  progress.finish();
  try {
    rec->finish();
  } catch (const OutputError& e) {
    return output_failed(e, *rec);
  }
  times.end = process_times_now();
  print_summary(spec.steps, ms, iterations, unconverged, drift.drift(), *rec);
  std::fputs(describe_run_times(times).c_str(), stdout);
  print_phases(spec.steps, phases);
  return kOk;
}

}  // namespace impulse::app
