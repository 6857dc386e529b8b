#pragma once
// The reference stepper: implicit Euler as an optimization [Martin et al. 2011;
// Gast and Schroeder 2015], the paper's eqs. 8-9:
//
//   x_m     = x_n + dt v_n + dt^2 g                                  (momentum step)
//   x_{n+1} = argmin_x  1/(2 dt^2) ||x - x_m||_M^2 + E_int(x) + E_contact(x) + D_friction(x)
//                                                                     (pins prescribed)
//   v_{n+1} = (x_{n+1} - x_n) / dt
//
// solved by NewtonSolver. The Potential (inertia + internal energies) and the
// CHOLMOD symbolic analysis are built on the first step of a model and reused;
// they are rebuilt only when the set of pinned vertices changes (a release).
#include <memory>

#include "sim/newton_solver.hpp"
#include "sim/step_potential.hpp"
#include "sim/stepper.hpp"

namespace impulse {

class ImplicitEulerStepper final : public Stepper {
 public:
  explicit ImplicitEulerStepper(NewtonOptions options = {});
  std::string name() const override { return "ie"; }
  const NewtonOptions& options() const { return newton_.options(); }
  /// Wall seconds each following step's solve may take (NewtonOptions::time_limit_seconds).
  void set_time_limit(double seconds) { newton_.set_time_limit(seconds); }

  /// The momentum step x_n + dt v_n + dt^2 g (#V by 3), pins not applied.
  static Positions momentum_step(const Model& model, const State& state);

 protected:
  void do_step(const Model& model, const State& state, State* next, StepStats* stats) override;

 private:
  NewtonSolver newton_;
  std::uint64_t bound_model_ = 0;  ///< Model::id() of the model the caches are for
  std::unique_ptr<StepPotential> step_;
};

}  // namespace impulse
