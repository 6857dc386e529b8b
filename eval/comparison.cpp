#include "eval/comparison.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>

#include "eval/step_problem.hpp"
#include "sim/constrained_implicit_euler_stepper.hpp"
#include "scenes/stepper_factory.hpp"
#include "sim/diagnostics.hpp"
#include "sim/momentum_drift.hpp"

namespace impulse {
namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const double pos = q * (v.size() - 1);
  const size_t lo = size_t(std::floor(pos)), hi = std::min(lo + 1, v.size() - 1);
  return v[lo] + (pos - lo) * (v[hi] - v[lo]);
}

nlohmann::json number(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

/// The diagonal of the rest shape's bounding box (m): the RMSE's scale.
double rest_diagonal(const Model& m) {
  const Positions& rest = m.rest_positions();
  return (rest.colwise().maxCoeff() - rest.colwise().minCoeff()).norm();
}

/// Runs one stepper for `steps` steps, recording states and series.
Rollout roll_out(const BuiltScene& scene, Stepper* stepper, int steps, std::vector<State>* states,
                 std::vector<State>* starts) {
  const Model& m = scene.model;
  Rollout r;
  State s = scene.initial, next;
  states->push_back(s);
  for (int n = 1; n <= steps; ++n) {
    try {
      stepper->step(m, s, &next);
    } catch (const std::exception& e) {
      r.finite = false;
      r.failure = "step " + std::to_string(n) + ": " + e.what();
      break;
    }
    starts->push_back(s);
    std::swap(s, next);
    states->push_back(s);
    r.ms.push_back(stepper->last_stats().total_ms);
  }
  return r;
}

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// The optimality gap (docs/design.md, Metrics) of `options.gap_samples` evenly
/// spaced steps of one rollout, from the stepper's own start states: against
/// the IE optimum (`ie` at options.gap_tolerance; a start whose solve does not
/// converge is counted in gap_skipped, not guessed) and, when `constrained` is
/// given (a free body), against the ie-constrained optimum. Records the seconds
/// both kinds of solve took, so that a user sees what the gaps cost, and stops
/// once they pass options.gap_budget_seconds (samples visited coarse to fine).
void measure_gaps(StepProblem& problem, ConstrainedImplicitEulerStepper* constrained,
                  const std::vector<State>& starts, const std::vector<State>& states,
                  const ComparisonOptions& options, Rollout* r) {
  const Model& m = problem.model();
  const int samples = std::min<int>(options.gap_samples, int(starts.size()));
  const std::vector<int> order = coarse_to_fine(samples);
  for (size_t visited = 0; visited < order.size(); ++visited) {
    const double spent = r->gap_seconds + r->gap_constrained_seconds;
    if (options.gap_budget_seconds > 0 && spent >= options.gap_budget_seconds) {
      r->gap_skipped_budget = int(order.size() - visited);
      break;
    }
    const int j = order[visited];
    const size_t k = samples == 1 ? 0 : size_t(std::lround(j * (starts.size() - 1.0) / (samples - 1)));
    const State& s0 = starts[k];
    const double phi = problem.potential(s0, states[k + 1].x);
    const double phi_m = problem.potential(s0, problem.momentum_step(s0));
    const double floor = 1e-14 * std::max(1.0, std::abs(phi_m));  // no span to measure against
    bool converged = false, out_of_time = false;
    State ie;
    auto t0 = std::chrono::steady_clock::now();
    try {
      // What is left of the budget bounds this solve too, so that one slow
      // solve cannot overrun it by minutes (the Armadillo's took 70 s of 10);
      // the first sample is solved in full, so every setting gets one.
      const double left = options.gap_budget_seconds > 0 && visited > 0 ? options.gap_budget_seconds - spent : 0.0;
      ie = problem.solve(s0, options.gap_tolerance, &converged, left, &out_of_time);
    } catch (const std::exception&) {
      converged = false;
    }
    r->gap_seconds += seconds_since(t0);
    if (out_of_time) {  // the budget ran out inside this solve: it and the rest are unmeasured
      r->gap_skipped_budget = int(order.size() - visited);
      break;
    }
    if (!converged) {
      ++r->gap_skipped;  // no trustworthy optimum from this start state
      continue;
    }
    const double phi_ie = problem.potential(s0, ie.x);
    if (phi_m - phi_ie > floor) r->gap.push_back((phi - phi_ie) / (phi_m - phi_ie));
    if (!constrained) continue;
    t0 = std::chrono::steady_clock::now();
    try {
      State c;
      constrained->step_from(m, s0, ie, &c);  // warm start: the IE optimum just solved
      const double phi_c = problem.potential(s0, c.x);
      if (phi_m - phi_c > floor) r->gap_constrained.push_back((phi - phi_c) / (phi_m - phi_c));
    } catch (const std::exception&) {
    }
    r->gap_constrained_seconds += seconds_since(t0);
  }
}

/// The IE reference at options.reference_tolerance (its states into *states)
/// and, unless disabled, the converged reference with its distance from IE.
void run_references(const BuiltScene& scene, int steps, const ComparisonOptions& options, Rollout* reference,
                    std::vector<State>* states, ConvergedReference* converged,
                    const std::function<void(const std::string&)>& progress) {
  if (progress) {
    std::ostringstream what;
    what << "reference (ie, tolerance " << options.reference_tolerance << ")";
    progress(what.str());
  }
  auto ref_stepper = make_stepper("ie", {{"tolerance", options.reference_tolerance}, {"max_iterations", 200}});
  std::vector<State> starts;
  *reference = roll_out(scene, ref_stepper.get(), steps, states, &starts);
  reference->label = "reference";

  *converged = ConvergedReference{};
  if (!options.converged_reference) return;
  *converged = converged_reference(scene, steps, options.converged, progress);
  const double diag = rest_diagonal(scene.model);
  const std::vector<State>& c = converged->states;
  for (size_t k = 0; k < c.size(); ++k)
    converged->rmse_vs_ie.push_back(k < states->size() ? position_rms(c[k].x, (*states)[k].x) / diag : std::nan(""));
}

/// What every rollout's series are measured against.
struct SeriesContext {
  const Model& model;
  const std::vector<State>& reference;   ///< the IE reference's states
  const ConvergedReference& converged;
};

/// The worst values of a rollout's series, for its summary.
struct SeriesTotals {
  MomentumDrift drift;
  double worst_com = 0;
};

/// A rollout's per-step series: time, momenta, centre-of-mass drift (against
/// the ballistic path of free bodies, else the reference's), RMSE against both
/// references (relative to the rest diagonal), penetration, finiteness.
SeriesTotals fill_series(const SeriesContext& c, const std::vector<State>& states, Rollout* r) {
  const Model& m = c.model;
  const int n = m.vertex_count();
  const double diag = rest_diagonal(m);
  const bool exchanges = !m.pin_groups().empty() || m.contact() != nullptr;
  MomentumDriftTracker drift(m, states.front(), exchanges);
  const Vec3 c0 = center_of_mass(m.masses(), states[0].x, 0, n);
  const Vec3 p0 = linear_momentum(m.masses(), states[0].v, 0, n);
  SeriesTotals totals;
  for (size_t k = 0; k < states.size(); ++k) {
    const State& s = states[k];
    const Vec3 com = center_of_mass(m.masses(), s.x, 0, n);
    r->t.push_back(s.t);
    r->P.push_back(linear_momentum(m.masses(), s.v, 0, n));
    r->L.push_back(angular_momentum(m.masses(), s.x, s.v, com, 0, n));
    const Vec3 expected = !exchanges ? Vec3(c0 + s.t * p0 / m.total_mass() + 0.5 * s.t * s.t * m.gravity())
                          : k < c.reference.size() ? center_of_mass(m.masses(), c.reference[k].x, 0, n)
                                                   : com;
    r->com_drift.push_back((com - expected).norm());
    totals.worst_com = std::max(totals.worst_com, r->com_drift.back());
    r->rmse.push_back(k < c.reference.size() ? position_rms(s.x, c.reference[k].x) / diag : std::nan(""));
    r->rmse_converged.push_back(k < c.converged.states.size() ? position_rms(s.x, c.converged.states[k].x) / diag
                                                              : std::nan(""));
    r->penetration.push_back(m.contact() ? m.contact()->statistics(s.x, s.t).max_penetration : 0.0);
    r->finite = r->finite && s.x.allFinite() && s.v.allFinite();
    if (k > 0) drift.add(s);
  }
  totals.drift = drift.drift();
  return totals;
}

/// The summary.json entry of one setting's rollout.
nlohmann::json summary_of(const StepperSetting& setting, const Rollout& r, const SeriesTotals& totals) {
  const double med = percentile(r.ms, 0.5);
  double worst_penetration = 0;
  for (double y : r.penetration) worst_penetration = std::max(worst_penetration, std::isfinite(y) ? y : worst_penetration);
  const MomentumDrift& d = totals.drift;
  nlohmann::json summary = {
      {"name", setting.name},
      {"options", setting.options},
      {"steps_completed", int(r.ms.size())},
      {"ms_per_step", {{"median", number(med)}, {"min", number(r.ms.empty() ? NAN : *std::min_element(r.ms.begin(), r.ms.end()))},
                       {"max", number(r.ms.empty() ? NAN : *std::max_element(r.ms.begin(), r.ms.end()))}}},
      {"fps", number(med > 0 ? 1000.0 / med : NAN)},
      {"linear_momentum_drift", {{"max_abs", number(d.max_linear_abs)}, {"max_rel", number(d.max_linear_rel())}}},
      {"angular_momentum_drift", {{"max_abs", number(d.max_angular_abs)}, {"max_rel", number(d.max_angular_rel())}}},
      {"momentum_drift_applicable", d.applicable},
      {"com_drift_max", number(totals.worst_com)},
      {"rmse_vs_reference", rmse_summary(r.rmse)},
      {"rmse_vs_converged", rmse_summary(r.rmse_converged)},
      {"optimality_gap", {{"median", number(percentile(r.gap, 0.5))}, {"p90", number(percentile(r.gap, 0.9))},
                          {"samples", int(r.gap.size())}, {"skipped_unconverged_reference", r.gap_skipped},
                          {"skipped_budget", r.gap_skipped_budget},
                          {"seconds", r.gap_seconds}}},
      {"optimality_gap_constrained",
       {{"median", number(percentile(r.gap_constrained, 0.5))}, {"p90", number(percentile(r.gap_constrained, 0.9))},
        {"samples", int(r.gap_constrained.size())}, {"seconds", r.gap_constrained_seconds}}},
      {"penetration_max", number(worst_penetration)},
      {"finite", r.finite},
  };
  if (!r.failure.empty()) summary["failure"] = r.failure;
  if (setting.speed_only) summary["speed_error_only"] = true;
  summary["family"] = setting.family.empty() ? setting.name : setting.family;
  return summary;
}

}  // namespace

std::vector<int> coarse_to_fine(int n) {
  std::vector<int> order;
  if (n <= 0) return order;
  order.push_back(0);
  if (n == 1) return order;
  order.push_back(n - 1);
  std::vector<std::pair<int, int>> level{{0, n - 1}}, next;
  while (!level.empty()) {
    next.clear();
    for (const auto& [a, b] : level) {
      if (b - a < 2) continue;
      const int mid = (a + b) / 2;
      order.push_back(mid);
      next.push_back({a, mid});
      next.push_back({mid, b});
    }
    level.swap(next);
  }
  return order;
}

/// {h1, h50, all} of an RMSE series (entry k after k steps; h50 is the last
/// entry in runs shorter than 50 steps; all: the mean over steps 1..).
nlohmann::json rmse_summary(const std::vector<double>& series) {
  const auto at = [&](size_t k) { return k < series.size() ? series[k] : std::nan(""); };
  double sum = 0;
  int counted = 0;
  for (size_t k = 1; k < series.size(); ++k)
    if (std::isfinite(series[k])) {
      sum += series[k];
      ++counted;
    }
  return {{"h1", number(at(1))},
          {"h50", number(series.empty() ? NAN : at(std::min<size_t>(50, series.size() - 1)))},
          {"all", number(counted ? sum / counted : NAN)}};
}

std::vector<Rollout> compare_steppers(const BuiltScene& scene, const std::vector<StepperSetting>& settings,
                                      const ComparisonOptions& options, Rollout* reference,
                                      ConvergedReference* converged,
                                      const std::function<void(const std::string&)>& progress) {
  const Model& m = scene.model;
  const int steps = options.steps > 0 ? options.steps : scene.spec.steps;
  std::vector<State> ref_states;
  run_references(scene, steps, options, reference, &ref_states, converged, progress);

  StepProblem problem(std::shared_ptr<const Model>(&m, [](const Model*) {}));
  ConstrainedOptions constrained_options;
  constrained_options.tolerance = 1e-9;
  ConstrainedImplicitEulerStepper constrained(constrained_options);
  bool has_free_body = false;
  for (size_t b = 0; b < m.bodies().size(); ++b) has_free_body = has_free_body || !m.body_is_pinned(int(b), 0.0);
  const SeriesContext context{m, ref_states, *converged};
  std::vector<Rollout> out;
  for (const StepperSetting& setting : settings) {
    if (progress) progress(setting.label);
    auto stepper = make_stepper(setting.name, setting.options, "steppers." + setting.name, options.weights);
    stepper->prepare(m);
    std::vector<State> states, starts;
    Rollout r = roll_out(scene, stepper.get(), steps, &states, &starts);
    r.label = setting.label;
    const SeriesTotals totals = fill_series(context, states, &r);
    measure_gaps(problem, has_free_body ? &constrained : nullptr, starts, states, options, &r);
    r.summary = summary_of(setting, r, totals);
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace impulse
