#include "sim/stepper.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>

namespace impulse {
namespace {

int first_non_finite_row(const Positions& p) {
  for (int i = 0; i < p.rows(); ++i)
    if (!p.row(i).allFinite()) return i;
  return -1;
}

}  // namespace

const char* stop_reason_name(StopReason r) {
  switch (r) {
    case StopReason::Tolerance: return "tolerance";
    case StopReason::Rounding: return "rounding";
    case StopReason::LineSearch: return "line_search";
    case StopReason::Cap: return "cap";
    case StopReason::Fixed: return "fixed";
    case StopReason::TimeLimit: return "time_limit";
    case StopReason::Stalled: return "stalled";
    case StopReason::None: break;
  }
  return "";
}

void Stepper::step(const Model& model, const State& state, State* next) {
  const int n = model.vertex_count();
  if (next == nullptr || next == &state)
    throw std::invalid_argument(name() + ": step() needs a distinct output state");
  if (state.x.rows() != n || state.v.rows() != n)
    throw std::invalid_argument(name() + ": state has " + std::to_string(state.x.rows()) +
                                " positions and " + std::to_string(state.v.rows()) +
                                " velocities; the model has " + std::to_string(n) + " vertices");
  if (!(model.dt() > 0.0)) throw std::invalid_argument(name() + ": dt must be positive");
  if (first_non_finite_row(state.x) >= 0 || first_non_finite_row(state.v) >= 0 ||
      !std::isfinite(state.t))
    throw std::invalid_argument(name() + ": input state at t = " + std::to_string(state.t) +
                                " is not finite");

  const auto start = std::chrono::steady_clock::now();
  stats_.iterations = 0;
  stats_.residual = 0.0;
  stats_.converged = true;
  stats_.stop_reason = StopReason::None;
  stats_.assembly_ms = stats_.factorization_ms = stats_.solve_ms = 0.0;
  stats_.line_search_ms = stats_.analysis_ms = stats_.contact_impulse = 0.0;
  stats_.residual_history.clear();
  stats_.newton_trace.clear();
  std::vector<double> layer_ms = std::move(stats_.neural.layer_ms);  // keeps its capacity
  layer_ms.clear();
  stats_.neural = NeuralPhaseTimes{};
  stats_.neural.layer_ms = std::move(layer_ms);
  do_step(model, state, next, &stats_);
  stats_.total_ms =
      std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();

  const int bad_x = first_non_finite_row(next->x), bad_v = first_non_finite_row(next->v);
  if (bad_x >= 0 || bad_v >= 0)
    throw SimulationError(name() + ": non-finite " + (bad_x >= 0 ? "position" : "velocity") +
                          " at vertex " + std::to_string(bad_x >= 0 ? bad_x : bad_v) +
                          " after the step from t = " + std::to_string(state.t));
}

}  // namespace impulse
