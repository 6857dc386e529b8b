#pragma once
// One time-step problem, for training (through the Python bindings), the
// optimality gap of `impulse compare`, and tests: a Model (from a scene or a
// dataset trajectory) with the eq. 9 potential
//   Phi(x) = 1/(2 dt^2) ||x - x_m||_M^2 + E_int(x) [+ E_contact(x) + D_friction(x)]
// of a start state, its gradient, the momentum step, and the IE solution.
#include <memory>

#include "sim/implicit_euler_stepper.hpp"
#include "sim/potential.hpp"
#include "sim/step_potential.hpp"

namespace impulse {

class StepProblem {
 public:
  explicit StepProblem(std::shared_ptr<const Model> model);
  const Model& model() const { return *model_; }

  /// x_m = x + dt v + dt^2 g with pins at t + dt (and contact resolved per vertex when the model has colliders).
  Positions momentum_step(const State& start) const;
  /// The neural steppers' second contact solve (penalty only) on positions a
  /// network predicted; y itself when the model has no colliders.
  Positions contact_after_network(const State& start, const Positions& y) const;
  bool has_contact() const { return contact_ != nullptr; }
  /// Phi at x for the step from `start` (pinned vertices must sit on their pins).
  double potential(const State& start, const Positions& x);
  /// Phi and its gradient (3V, zero on pinned vertices).
  double potential_and_gradient(const State& start, const Positions& x, Eigen::VectorXd* gradient);
  /// The IE step from `start` at a tolerance; *converged (if given) says
  /// whether Newton met it within 200 iterations. One `ie` stepper is kept per
  /// tolerance, so its symbolic factorization and caches serve every solve.
  /// With time_limit_seconds > 0 the solve stops once it has run that long
  /// (not converged; *out_of_time, if given, says so).
  State solve(const State& start, double tolerance, bool* converged = nullptr, double time_limit_seconds = 0,
              bool* out_of_time = nullptr);
  std::vector<char> pinned_mask(double t_end) const { return model_->pinned_mask(t_end); }

 private:
  void begin(const State& start);

  std::shared_ptr<const Model> model_;
  StepPotential step_;                             // eq. 9: inertia, internal, contact terms
  std::unique_ptr<MomentumStepContact> contact_;   // the momentum step's per-vertex contact
  std::unique_ptr<ImplicitEulerStepper> ie_;
};

}  // namespace impulse
