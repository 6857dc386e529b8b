// `impulse compare SCENE --steppers ie,momentum-gnn,mgn,mgn-vp --out DIR`: runs
// every stepper (and a tight-tolerance IE reference) on a scene and writes
// summary.json, series.csv, report.md and the figures (python/impulse/report.py).
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "io/child_process.hpp"
#include "app/commands.hpp"
#include "eval/comparison.hpp"
#include "io/output_error.hpp"
#include "io/install_layout.hpp"
#include "eval/pareto.hpp"
#include "io/json_reader.hpp"
#include "scenes/stepper_factory.hpp"
#include "scene_format/stepper_settings.hpp"

#ifndef IMPULSE_PYTHON
#define IMPULSE_PYTHON "/usr/bin/python3"
#endif

namespace impulse::app {
namespace {

int invalid(const std::string& m) {
  std::fprintf(stderr, "impulse compare: %s\n", m.c_str());
  return kInvalidInput;
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::stringstream ss(s);
  for (std::string item; std::getline(ss, item, sep);)
    if (!item.empty()) out.push_back(item);
  return out;
}

std::string series_csv(const std::vector<Rollout>& rollouts) {
  std::ostringstream f;
  f.precision(17);
  f << "label,step,t,px,py,pz,Lx,Ly,Lz,com_drift,rmse,rmse_converged,penetration,ms\n";
  auto rows = [&](const Rollout& r) {
    for (size_t k = 0; k < r.t.size(); ++k)
      f << '"' << r.label << '"' << ',' << k << ',' << r.t[k] << ',' << r.P[k].x() << ',' << r.P[k].y() << ','
        << r.P[k].z() << ',' << r.L[k].x() << ',' << r.L[k].y() << ',' << r.L[k].z() << ',' << r.com_drift[k]
        << ',' << r.rmse[k] << ',' << r.rmse_converged[k] << ',' << r.penetration[k] << ',' << (k > 0 && k - 1 < r.ms.size() ? r.ms[k - 1] : 0.0)
        << '\n';
  };
  for (const Rollout& r : rollouts) rows(r);
  return f.str();
}

/// The settings of --steppers (scene_format/stepper_settings.hpp), each checked by
/// building its stepper, plus ie's speed sweep unless --no-speed-sweep.
std::vector<StepperSetting> compare_settings(const CompareArgs& a, const SceneSpec& spec, const BuiltScene& scene,
                                             const std::map<std::string, std::string>& weights,
                                             WeightsCache* cache) {
  std::vector<StepperSetting> settings;
  auto add = [&](const StepperSetting& s) {
    for (const StepperSetting& t : settings)
      if (t.label == s.label) throw std::invalid_argument("the setting '" + s.label + "' is listed twice");
    settings.push_back(s);
  };
  for (const SettingSpec& spec_of : parse_stepper_settings(a.steppers, stepper_names())) {
    const std::string& name = spec_of.name;
    const auto w = weights.find(name);
    nlohmann::json options =
        scene_stepper_options(spec.stepper_options, scene.model, name, w == weights.end() ? "" : w->second);
    options.update(spec_of.options);
    try {
      make_stepper(name, options, "steppers." + name, cache)->prepare(scene.model);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(spec_of.label + ": " + e.what());
    }
    add({spec_of.label, name, options, false, name});
    if (name == "ie" && spec_of.options.empty() && !a.no_sweep) {
      for (double tol : {1e-2, 1e-3, 1e-4}) {
        std::ostringstream label;
        label << "ie (tol " << tol << ")";
        nlohmann::json o = options;
        o["tolerance"] = tol;
        add({label.str(), "ie", o, true, "ie"});
      }
      nlohmann::json o = options;
      o["max_iterations"] = 2;
      add({"ie (2 iterations)", "ie", o, true, "ie"});
    }
  }
  return settings;
}

/// summary.json's "pareto": per error measure, the labels on the front of
/// ms/step (median) against it.
nlohmann::json pareto_lists(const std::vector<Rollout>& rollouts, bool with_converged) {
  nlohmann::json out = nlohmann::json::object();
  const auto value = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : std::nan(""); };
  std::vector<std::pair<std::string, std::string>> measures{{"rmse_vs_reference", "all"}, {"optimality_gap", "median"}};
  if (with_converged) measures.push_back({"rmse_vs_converged", "all"});
  for (const auto& [key, field] : measures) {
    std::vector<SpeedError> points;
    for (const Rollout& r : rollouts)
      points.push_back({value(r.summary["ms_per_step"]["median"]), value(r.summary[key][field])});
    nlohmann::json labels = nlohmann::json::array();
    for (size_t i : pareto_front(points)) labels.push_back(rollouts[i].label);
    out[key + "_" + field] = labels;
  }
  return out;
}

/// summary.json's "converged_reference": the scheme, its sub-steps, the
/// halving test, and how far implicit Euler at the scene's dt is from it.
nlohmann::json converged_summary(const ConvergedReference& c, const ConvergedReferenceOptions& o) {
  const auto number = [](double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); };
  nlohmann::json j = {{"scheme", "implicit midpoint"},
                      {"substeps", c.substeps},
                      {"halving_change", number(c.halving_change)},
                      {"halving_threshold", o.change},
                      {"converged", c.converged},
                      {"frames", int(c.states.size())},
                      {"reference_rmse_vs_converged_all", rmse_summary(c.rmse_vs_ie)["all"]}};
  if (!c.failure.empty()) j["failure"] = c.failure;
  return j;
}

}  // namespace

void add_compare_command(CLI::App& app, CompareArgs* a) {
  CLI::App* c = app.add_subcommand("compare", "Run several steppers on a scene and compare momentum, error and speed");
  c->add_option("scene", a->scene, "Scene file (JSON)")->required();
  c->add_option("--steppers", a->steppers,
                "Comma-separated settings NAME[:KEY=V1|V2...] (default ie,momentum-gnn,mgn,mgn-vp; docs/cli.md)");
  c->add_option("--steps", a->steps, "Steps (default: the scene's)");
  c->add_option("--reference", a->reference, "Reference stepper (only ie)");
  c->add_option("--weights", a->weights, "NAME=FILE[,NAME=FILE...]: weights per network stepper");
  c->add_option("--gap-samples", a->gap_samples, "Steps at which the optimality gap is measured (default 20)");
  c->add_option("--gap-budget", a->gap_budget,
                "Seconds the gap solves of one setting may take (default 30; 0: no limit; the rest are skipped_budget)")
      ->check(CLI::Range(0.0, 1e9));
  c->add_flag("--no-speed-sweep", a->no_sweep, "Skip the extra IE tolerance settings of the speed-error plot");
  c->add_option("--converged-substeps", a->converged_substeps,
                "Sub-steps per frame of the converged reference (default: doubled from 2 until halving changes it < 1%)")
      ->check(CLI::Range(1, 4096));
  c->add_flag("--no-converged-reference", a->no_converged, "Skip the converged (implicit midpoint) reference");
  c->add_option("--out", a->out, "Output directory")->required();
  c->add_flag("--force", a->force, "Overwrite an existing comparison in the output directory");
}

int compare_command(const CompareArgs& a) {
  if (a.reference != "ie") return invalid("--reference: only ie is a reference stepper");
  SceneSpec spec;
  BuiltScene scene;
  try {
    spec = parse_scene_file(a.scene);
    scene = build_scene(spec);
  } catch (const std::invalid_argument& e) {
    return invalid(e.what());
  }
  std::map<std::string, std::string> weights;
  for (const auto& kv : split(a.weights, ',')) {
    const auto eq = kv.find('=');
    if (eq == std::string::npos) return invalid("--weights: expected NAME=FILE, got '" + kv + "'");
    weights[kv.substr(0, eq)] = kv.substr(eq + 1);
  }
  WeightsCache weights_read;  // each weights file read once, for the checks and every setting
  std::vector<StepperSetting> settings;
  try {
    settings = compare_settings(a, spec, scene, weights, &weights_read);
  } catch (const std::invalid_argument& e) {
    return invalid(e.what());
  }
  const std::filesystem::path dir = a.out;
  if (std::filesystem::exists(dir / "summary.json") && !a.force)
    return invalid((dir / "summary.json").string() + " exists; pass --force to overwrite it");
  std::error_code made;
  std::filesystem::create_directories(dir, made);
  if (made) {
    std::fprintf(stderr, "impulse compare: output failed: %s: creating the directory: %s\n", dir.c_str(),
                 made.message().c_str());
    return kOutputFailed;
  }

  ComparisonOptions opt;
  opt.steps = a.steps.value_or(0);
  opt.gap_samples = a.gap_samples;
  opt.gap_budget_seconds = a.gap_budget;
  opt.converged_reference = !a.no_converged;
  opt.converged.substeps = a.converged_substeps;
  opt.weights = &weights_read;
  Rollout reference;
  ConvergedReference converged;
  std::vector<Rollout> rollouts;
  try {
    const auto start = std::chrono::steady_clock::now();
    const auto progress = [&](const std::string& what) {
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      std::fprintf(stderr, "[%7.1f s] running %s\n", s, what.c_str());
    };
    rollouts = compare_steppers(scene, settings, opt, &reference, &converged, progress);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "impulse compare: %s\n", e.what());
    return kSimulationFailed;
  }
  nlohmann::json summary = {{"scene", spec.file.string()},
                            {"steps", opt.steps > 0 ? opt.steps : spec.steps},
                            {"dt", spec.dt},
                            {"reference", {{"stepper", "ie"}, {"tolerance", opt.reference_tolerance}}},
                            {"steppers", nlohmann::json::object()}};
  for (const Rollout& r : rollouts) summary["steppers"][r.label] = r.summary;
  summary["pareto"] = pareto_lists(rollouts, opt.converged_reference);
  if (opt.converged_reference) summary["converged_reference"] = converged_summary(converged, opt.converged);
  try {
    write_text_atomically(dir / "summary.json", summary.dump(2) + "\n", "writing the summary");
    write_text_atomically(dir / "series.csv", series_csv(rollouts), "writing the series");
  } catch (const OutputError& e) {
    std::fprintf(stderr, "impulse compare: output failed: %s; the comparison ran but is not saved\n", e.what());
    return kOutputFailed;
  }

  if (opt.converged_reference)
    std::printf("converged reference: implicit midpoint at dt/%d (halving changed it by %.2g of the motion)%s\n",
                converged.substeps, converged.halving_change, converged.failure.empty() ? "" : " - FAILED, see summary.json");
  std::printf("%-34s %10s %12s %12s %12s %12s %12s %10s\n", "stepper", "ms/step", "P drift rel", "L drift rel",
              "rmse vs ie", "rmse vs conv", "gap median", "finite");
  for (const Rollout& r : rollouts) {
    const auto& s = r.summary;
    auto show = [](const nlohmann::json& v) { return v.is_null() ? std::nan("") : v.get<double>(); };
    std::printf("%-34s %10.3f %12.3e %12.3e %12.3e %12.3e %12.3e %10s\n", r.label.c_str(), show(s["ms_per_step"]["median"]),
                show(s["linear_momentum_drift"]["max_rel"]), show(s["angular_momentum_drift"]["max_rel"]),
                show(s["rmse_vs_reference"]["all"]), show(s["rmse_vs_converged"]["all"]), show(s["optimality_gap"]["median"]),
                r.finite ? "yes" : "NO");
  }
  // The figures and report.md: python3 -m impulse.report DIR, by an argument vector (no shell).
  const std::string python_dir = python_package_dir().string();
  const int status = run_child(IMPULSE_PYTHON, {IMPULSE_PYTHON, "-m", "impulse.report", dir.string()},
                               {{"PYTHONPATH=" + python_dir}});
  if (status == kOutputFailed) {  // impulse.report said why, in one line
    std::fprintf(stderr, "impulse compare: summary.json and series.csv are kept in %s\n", dir.c_str());
    return kOutputFailed;
  }
  if (status != 0) {
    std::fprintf(stderr, "impulse compare: making the figures and report.md failed (%s -m impulse.report %s, PYTHONPATH=%s: %s)\n",
                 IMPULSE_PYTHON, dir.c_str(), python_dir.c_str(),
                 status < 0 ? "could not run it" : ("exit status " + std::to_string(status)).c_str());
    return kFailure;
  }
  std::printf("wrote %s/{summary.json, series.csv, report.md, *.png}\n", dir.c_str());
  return kOk;
}

}  // namespace impulse::app
