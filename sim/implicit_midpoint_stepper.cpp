#include "sim/implicit_midpoint_stepper.hpp"

#include "sim/model.hpp"

namespace impulse {

ImplicitMidpointStepper::ImplicitMidpointStepper(NewtonOptions options) : newton_(options) {}
ImplicitMidpointStepper::~ImplicitMidpointStepper() = default;

void ImplicitMidpointStepper::do_step(const Model& model, const State& state, State* next, StepStats* stats) {
  bool pattern_changed = false;
  if (bound_model_ != model.id() || step_ == nullptr) {
    step_ = std::make_unique<StepPotential>(model, 0.5 * model.dt());
    newton_.set_masses(model.masses());
    bound_model_ = model.id();
    pattern_changed = true;
  }
  const double h = model.dt(), t_end = state.t + h;
  pattern_changed = step_->update_pins(model, t_end) || pattern_changed;
  const std::vector<char>& pinned = step_->pinned();
  Positions y_hat = state.x + 0.5 * h * state.v;
  y_hat.rowwise() += (0.25 * h * h * model.gravity()).transpose();
  step_->begin_step(state, t_end, y_hat);
  // Pinned vertices: y at the midpoint of x_n and their target at t + h.
  Positions end = state.x;
  model.apply_pin_targets(t_end, &end);
  Positions y = y_hat;
  for (int v = 0; v < model.vertex_count(); ++v)
    if (pinned[v]) y.row(v) = 0.5 * (state.x.row(v) + end.row(v));
  newton_.minimize(&step_->potential(), 0.5 * h, model.characteristic_length(), pattern_changed, &y, stats);
  next->x = 2.0 * y - state.x;
  next->v = 4.0 * (y - state.x) / h - state.v;
  for (int v = 0; v < model.vertex_count(); ++v)  // the pins' own velocity, as ie's
    if (pinned[v]) next->v.row(v) = (end.row(v) - state.x.row(v)) / h;
  next->t = t_end;
  stats->contact_impulse = step_->contact_impulse(y, h);
}

}  // namespace impulse
