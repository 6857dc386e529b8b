#include "eval/step_problem.hpp"

#include "sim/momentum_step.hpp"

#include <numeric>

namespace impulse {

StepProblem::StepProblem(std::shared_ptr<const Model> model)
    : model_(std::move(model)), step_(*model_, model_->dt()) {
  if (model_->contact()) contact_ = model_->contact()->make_momentum_step_contact(*model_);
}

Positions StepProblem::momentum_step(const State& s) const {
  return impulse::momentum_step(*model_, s, contact_.get());
}

Positions StepProblem::contact_after_network(const State& s, const Positions& y) const {
  Positions x = y;
  if (contact_) contact_->separate(s, s.t + model_->dt(), model_->pinned_mask(s.t + model_->dt()), &x);
  return x;
}

void StepProblem::begin(const State& s) {
  // The inertia term is centred on the collision-free momentum step (eq. 9);
  // contact enters through its own terms.
  const double t_end = s.t + model_->dt();
  step_.update_pins(*model_, t_end);
  step_.begin_step(s, t_end, ImplicitEulerStepper::momentum_step(*model_, s));
}

double StepProblem::potential(const State& s, const Positions& x) {
  begin(s);
  return step_.potential().value(x);
}

double StepProblem::potential_and_gradient(const State& s, const Positions& x, Eigen::VectorXd* g) {
  begin(s);
  const double value = step_.potential().value(x);
  g->setZero(x.size());
  for (const Energy* e : step_.potential().terms()) *g += e->gradient(x);
  const auto& pinned = step_.pinned();
  for (int v = 0; v < model_->vertex_count(); ++v)
    if (pinned[v]) g->segment<3>(3 * v).setZero();
  return value;
}

State StepProblem::solve(const State& s, double tolerance, bool* converged, double time_limit_seconds,
                         bool* out_of_time) {
  if (!ie_ || ie_->options().tolerance != tolerance) {
    NewtonOptions o;
    o.tolerance = tolerance;
    o.max_iterations = 200;
    ie_ = std::make_unique<ImplicitEulerStepper>(o);
  }
  ie_->set_time_limit(time_limit_seconds);
  State next;
  ie_->step(*model_, s, &next);
  if (converged) *converged = ie_->last_stats().converged;
  if (out_of_time) *out_of_time = ie_->last_stats().stop_reason == StopReason::TimeLimit;
  return next;
}

}  // namespace impulse
