#pragma once
// `impulse compare`: every stepper on one scene, measured the same way
// (docs/design.md, Metrics), against a reference rollout (IE at a tight tolerance).
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eval/converged_reference.hpp"
#include "scenes/scene_builder.hpp"
#include "scenes/stepper_factory.hpp"
#include "sim/stepper.hpp"

namespace impulse {

struct StepperSetting {
  std::string label;    ///< e.g. "ie", "ie (tol 1e-3)", "momentum-gnn"
  std::string name;     ///< stepper name for the factory
  nlohmann::json options;
  bool speed_only = false;  ///< extra settings for the speed-error plot
  std::string family;       ///< the curve it belongs to in the speed-error plot (the stepper name)
};

/// Per-step series of one rollout.
struct Rollout {
  std::string label;
  std::vector<double> t, ms, rmse, com_drift, penetration;
  std::vector<double> rmse_converged;  ///< against the converged reference (NaN without one)
  std::vector<Vec3> P, L;       ///< linear momentum, angular momentum about the centre of mass
  std::vector<double> gap;      ///< optimality gap of sampled steps
  int gap_skipped = 0;          ///< samples whose IE optimum did not converge
  int gap_skipped_budget = 0;   ///< samples not measured: the gap budget was spent
  std::vector<double> gap_constrained;  ///< the same against ie-constrained (free bodies only)
  double gap_seconds = 0, gap_constrained_seconds = 0;  ///< wall time of the gaps' IE and ie-constrained solves
  bool finite = true;
  std::string failure;
  nlohmann::json summary;       ///< the summary.json entry
};

struct ComparisonOptions {
  int steps = 0;                ///< 0: the scene's
  double reference_tolerance = 1e-8;
  int gap_samples = 20;         ///< steps at which the optimality gap is measured
  double gap_tolerance = 1e-6;  ///< IE tolerance of each gap's optimum
  /// Wall seconds the gap solves of one setting may take (IE and ie-constrained
  /// together; <= 0: no limit). The samples are visited coarse to fine (first,
  /// last, middle, quarters, ...), so the ones measured before the budget ran out
  /// still span the rollout; the rest are counted in `skipped_budget`.
  double gap_budget_seconds = 30;
  bool converged_reference = true;  ///< also measure against the converged reference
  ConvergedReferenceOptions converged;
  /// The command's network weights (each file read once for all settings);
  /// nullptr: every setting reads its own.
  WeightsCache* weights = nullptr;
};

/// 0 .. n-1 ordered coarse to fine: 0, n-1, then the midpoints of the
/// intervals so far, level by level (n = 9: 0 8 4 2 6 1 3 5 7); the order in
/// which compare measures its gap samples.
std::vector<int> coarse_to_fine(int n);

/// {h1, h50, all} of an RMSE series (entry k after k steps; h50 is the last
/// entry in runs shorter than 50 steps; all: the mean over steps 1.., NaN skipped).
nlohmann::json rmse_summary(const std::vector<double>& series);

/// Runs the reference, the converged reference (unless disabled; its
/// rmse_vs_ie series is filled) and every setting; fills each Rollout's series
/// and summary.
std::vector<Rollout> compare_steppers(const BuiltScene& scene, const std::vector<StepperSetting>& settings,
                                      const ComparisonOptions& options, Rollout* reference,
                                      ConvergedReference* converged,
                                      const std::function<void(const std::string&)>& progress = {});

}  // namespace impulse
