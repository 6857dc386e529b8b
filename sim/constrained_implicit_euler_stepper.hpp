#pragma once
// `ie-constrained`: the momentum-conserving implicit-Euler optimum (the paper,
// sec. 4.1: MomentumGNN's step approximates "the momentum-conserving, i.e.
// constrained, solution closest to the implicit Euler step"):
//
//   min_x Phi(x)   s.t.  sum_{i in b} m_i (x_i - x_n,i)/dt           = P_b
//                        sum_{i in b} m_i x_i x (x_i - x_n,i)/dt     = L_b      for every free body b
//
// with Phi the eq. 9 potential (plus contact terms), and P_b, L_b the linear
// and angular momentum (about the origin) of b's momentum step, contact
// included as for the neural steppers. Bodies with pins are not constrained.
// Because x x x = 0, the angular constraint is (1/dt) sum m x_n,i x x_i: both
// constraints are linear in x, so the Lagrangian's Hessian is Phi's. Solved by
// Ipopt [Waechter and Biegler 2006] with the exact sparse Hessian, warm-started
// from the implicit-Euler solution.
#include <memory>
#include <string>

#include "sim/implicit_euler_stepper.hpp"

namespace impulse {

struct ConstrainedOptions {
  double tolerance = 1e-10;        ///< Ipopt `tol`
  int max_iterations = 200;        ///< Ipopt `max_iter`
  std::string linear_solver = "mumps";
  int print_level = 0;             ///< Ipopt's output (0: none)
  NewtonOptions warm_start;        ///< the IE solve that starts Ipopt
};

class ConstrainedImplicitEulerStepper final : public Stepper {
 public:
  explicit ConstrainedImplicitEulerStepper(ConstrainedOptions options = {});
  ~ConstrainedImplicitEulerStepper() override;
  std::string name() const override { return "ie-constrained"; }
  const ConstrainedOptions& options() const { return options_; }
  /// The constraint residual |C(x) - target|_inf of the last step (kg m/s, kg m^2/s).
  double last_constraint_violation() const { return violation_; }
  /// Whether the last step needed Ipopt (false: no free body, so it is the IE step).
  bool last_step_was_constrained() const { return constrained_; }
  /// The same step, warm-started from an implicit-Euler solution the caller
  /// already has (`impulse compare`'s gaps solve IE first): skips step 1's
  /// Newton solve. `ie_solution` must be the IE step from `state`; no checks.
  void step_from(const Model& model, const State& state, const State& ie_solution, State* next);

  /// The constraint functions C(x) (6 per listed body: P then L about the
  /// origin, with v = (x - x_n)/dt) and their Jacobian dC/dx (6B x 3V, dense;
  /// for tests: Ipopt gets the same entries in sparse form).
  static Eigen::VectorXd constraints(const Model& model, const State& start, const std::vector<int>& bodies,
                                     const Positions& x);
  static Eigen::MatrixXd constraint_jacobian(const Model& model, const State& start,
                                             const std::vector<int>& bodies);

 protected:
  void do_step(const Model& model, const State& state, State* next, StepStats* stats) override;
  /// Loads the Ipopt module (sim/nlp_solver.hpp) ahead of the run, so that a
  /// missing or foreign module is bad input (std::invalid_argument naming it),
  /// found before the first step.
  void do_prepare(const Model& model) override;

 private:
  struct Problem;
  void bind(const Model& model);
  /// Steps 2 and 3: Ipopt from the IE solution in *next, which it replaces.
  void constrain(const Model& model, const State& state, State* next, StepStats* stats);
  ConstrainedOptions options_;
  ImplicitEulerStepper ie_;
  std::unique_ptr<Problem> problem_;
  std::uint64_t bound_ = 0;  ///< Model::id() of the model problem_ is for
  double violation_ = 0.0;
  bool constrained_ = false;
};

}  // namespace impulse
