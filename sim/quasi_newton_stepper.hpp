#pragma once
// `ie-qn`: implicit Euler (the paper's eq. 9, as `ie`) minimized by L-BFGS with
// the prefactored rest-state Hessian (QuasiNewtonSolver; Liu, Bouaziz and Kavan
// 2017). From the momentum step, either a fixed number of iterations per step
// (the real-time use: cheap and approximate) or to a tolerance; many iterations
// converge to `ie`'s solution. The network steppers' refinement
// (refine_iterations) runs the same iterations from the network's output.
#include <memory>

#include "sim/quasi_newton_solver.hpp"
#include "sim/rest_step_hessian.hpp"
#include "sim/step_potential.hpp"
#include "sim/stepper.hpp"

namespace impulse {

class QuasiNewtonStepper final : public Stepper {
 public:
  explicit QuasiNewtonStepper(QuasiNewtonOptions options = {});
  std::string name() const override { return "ie-qn"; }
  const QuasiNewtonOptions& options() const { return solver_.options(); }

  /// `iterations` L-BFGS iterations (0: to the tolerance) on the step from
  /// `state`, starting from *x; pinned vertices are set to their targets at
  /// t + dt first. Contact and friction terms are those of the step from `state`.
  void refine(const Model& model, const State& state, int iterations, Positions* x, StepStats* stats);

 protected:
  void do_step(const Model& model, const State& state, State* next, StepStats* stats) override;

 private:
  void bind(const Model& model);
  /// Refactors H0 when the pinned set at t_end differs from the factored one.
  void update_pins(const Model& model, double t_end, StepStats* stats);

  QuasiNewtonSolver solver_;
  std::uint64_t bound_model_ = 0;  ///< Model::id() of the model the caches are for
  std::unique_ptr<StepPotential> step_;            ///< what is minimized
  std::unique_ptr<RestStepHessian> rest_hessian_;  ///< H0, assembled per pin set
  bool factored_ = false;
};

}  // namespace impulse
