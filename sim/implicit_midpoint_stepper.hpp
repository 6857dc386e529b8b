#pragma once
// `midpoint`: the implicit midpoint rule, second order and momentum conserving,
// as a minimization solved by the same Newton and CHOLMOD as `ie`. It is the
// integrator of `impulse compare`'s converged reference (run at a sub-step
// dt/N: eval/converged_reference.hpp), the error axis against the true motion.
//
// The rule  x_{n+1} = x_n + h (v_n + v_{n+1})/2,  M (v_{n+1} - v_n) = h f(y),
// y = (x_n + x_{n+1})/2, f = -grad E + M g. Since y - x_n = h (v_n + v_{n+1})/4,
// v_{n+1} = 4 (y - x_n)/h - v_n, and the momentum equation becomes
// M (y - x_n - (h/2) v_n) = (h/2)^2 f(y): an implicit-Euler step of h/2,
//
//   y = argmin_y  1/(2 (h/2)^2) ||y - y_hat||_M^2 + E(y),
//   y_hat = x_n + (h/2) v_n + (h/2)^2 g,
//   x_{n+1} = 2 y - x_n,   v_{n+1} = 4 (y - x_n)/h - v_n.
//
// Its optimum conserves linear momentum and, the internal forces being those of
// a rotation-invariant energy, angular momentum about any point (the midpoint
// rule preserves quadratic invariants); energy is not dissipated numerically.
// Pinned vertices: y is held at the midpoint of x_n and the pin target at
// t + h, and their velocity is the pin's finite difference, as in `ie`.
// Contact penalty and friction terms enter at y as they enter `ie`'s end-of-step
// potential (then the scheme is not second order across an impact).
#include <memory>

#include "sim/newton_solver.hpp"
#include "sim/step_potential.hpp"
#include "sim/stepper.hpp"

namespace impulse {

class ImplicitMidpointStepper final : public Stepper {
 public:
  explicit ImplicitMidpointStepper(NewtonOptions options = {});
  ~ImplicitMidpointStepper() override;
  std::string name() const override { return "midpoint"; }

 protected:
  void do_step(const Model& model, const State& state, State* next, StepStats* stats) override;

 private:
  NewtonSolver newton_;
  std::uint64_t bound_model_ = 0;  ///< Model::id() of the model the caches are for
  std::unique_ptr<StepPotential> step_;  ///< inertia at h/2
};

}  // namespace impulse
