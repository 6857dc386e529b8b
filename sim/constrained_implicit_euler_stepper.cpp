#include "sim/constrained_implicit_euler_stepper.hpp"

#include <chrono>
#include <cstdio>
#include <stdexcept>

#include "sim/contact_system.hpp"
#include "sim/body_momentum.hpp"
#include "sim/momentum_step.hpp"
#include "sim/nlp_solver.hpp"
#include "sim/potential.hpp"
#include "sim/step_potential.hpp"

namespace impulse {
namespace {

/// The NLP over the free DOFs of one step, for the NLP-solver module (Ipopt).
class StepNlp final : public EqualityConstrainedNlp {
 public:
  StepNlp(Potential* potential, const Model& model, const State& start, const Positions& base,
          const Positions& x_warm, const std::vector<int>& bodies, const std::vector<double>& targets)
      : pot_(potential), model_(model), start_(start), base_(base), warm_(x_warm), bodies_(bodies),
        targets_(targets) {}

  Positions solution;

  int variables() const override { return pot_->free_dof_count(); }
  int constraints() const override { return 6 * int(bodies_.size()); }
  int jacobian_nonzeros() const override {
    int nnz = 0;
    for (int b : bodies_) nnz += 3 * free_vertices(b) + 6 * free_vertices(b);  // P: 3 per vertex; L: 6 per vertex
    return nnz;
  }
  int hessian_nonzeros() const override { return int(pot_->pattern().nonzeros()); }
  double target(int j) const override { return targets_[size_t(j)]; }

  void starting_point(double* x) const override {
    for (int v = 0; v < model_.vertex_count(); ++v) {
      const int f = pot_->free_dof(v);
      if (f >= 0)
        for (int c = 0; c < 3; ++c) x[f + c] = warm_(v, c);
    }
  }

  bool objective(const double* x, double* f) override {
    *f = pot_->value(positions(x));
    return std::isfinite(*f);
  }

  void objective_gradient(const double* x, double* g) override {
    derivatives(x);
    for (int i = 0; i < variables(); ++i) g[i] = grad_[i];
  }

  void constraint_values(const double* x, double* g) override {
    const Positions p = positions(x);
    for (size_t k = 0; k < bodies_.size(); ++k) {
      const Body& body = model_.bodies()[bodies_[k]];
      const MomentumTarget PL = step_momentum(model_.masses(), start_.x, p, model_.dt(), body.first_vertex,
                                              body.first_vertex + body.vertex_count);
      for (int c = 0; c < 3; ++c) {
        g[6 * k + c] = PL.linear[c];
        g[6 * k + 3 + c] = PL.angular[c];
      }
    }
  }

  void constraint_jacobian(int* rows, int* cols, double* values) override {
    int k = 0;
    for (size_t b = 0; b < bodies_.size(); ++b) {
      const Body& body = model_.bodies()[bodies_[b]];
      for (int i = body.first_vertex; i < body.first_vertex + body.vertex_count; ++i) {
        const int f = pot_->free_dof(i);
        if (f < 0) continue;
        const double m_dt = model_.masses()[i] / model_.dt();
        const Vec3 xn = start_.x.row(i).transpose();
        // dP/dx_i = m/dt I.
        for (int c = 0; c < 3; ++c, ++k) {
          if (values == nullptr) {  // the structure (sim/nlp_solver.hpp)
            rows[k] = int(6 * b + c);
            cols[k] = f + c;
          } else {
            values[k] = m_dt;
          }
        }
        // dL/dx_i = m/dt [x_n,i]_x (off-diagonal entries only).
        const Mat3 X = m_dt * cross_matrix(xn);
        const int pairs[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};
        for (const auto& rc : pairs) {
          if (values == nullptr) {
            rows[k] = int(6 * b + 3 + rc[0]);
            cols[k] = f + rc[1];
          } else {
            values[k] = X(rc[0], rc[1]);
          }
          ++k;
        }
      }
    }
  }

  void objective_hessian(const double* x, double factor, int* rows, int* cols, double* values) override {
    const UpperPattern& p = pot_->pattern();
    if (values == nullptr) {  // lower triangle: (row, col) of our upper pattern transposed
      int k = 0;
      for (int c = 0; c < p.n; ++c)
        for (int q = p.col_ptr[c]; q < p.col_ptr[c + 1]; ++q, ++k) {
          rows[k] = c;
          cols[k] = p.row_idx[q];
        }
      return;
    }
    derivatives(x);
    for (size_t k = 0; k < hess_.size(); ++k) values[k] = factor * hess_[k];
  }

  void finish(const double* x) override { solution = positions(x); }

 private:
  int free_vertices(int b) const {
    const Body& body = model_.bodies()[b];
    int n = 0;
    for (int i = body.first_vertex; i < body.first_vertex + body.vertex_count; ++i) n += pot_->free_dof(i) >= 0;
    return n;
  }

  Positions positions(const double* x) const {
    Positions p = base_;
    for (int v = 0; v < model_.vertex_count(); ++v) {
      const int f = pot_->free_dof(v);
      if (f >= 0)
        for (int c = 0; c < 3; ++c) p(v, c) = x[f + c];
    }
    return p;
  }

  void derivatives(const double* x) {
    const int n = pot_->free_dof_count();
    if (have_ && std::equal(x, x + n, cached_x_.begin())) return;
    cached_x_.assign(x, x + n);
    pot_->gradient_and_hessian(positions(x), /*project_spd=*/false, &grad_, &hess_);
    have_ = true;
  }

  Potential* pot_;
  const Model& model_;
  const State& start_;
  const Positions& base_;
  const Positions& warm_;
  const std::vector<int>& bodies_;
  const std::vector<double>& targets_;
  std::vector<double> cached_x_;
  Eigen::VectorXd grad_;
  std::vector<double> hess_;
  bool have_ = false;
};

}  // namespace

struct ConstrainedImplicitEulerStepper::Problem {
  std::unique_ptr<StepPotential> step;             ///< eq. 9: inertia, internal, contact terms
  std::unique_ptr<MomentumStepContact> contact;    ///< the momentum step's per-vertex contact
};

Eigen::VectorXd ConstrainedImplicitEulerStepper::constraints(const Model& model, const State& start,
                                                             const std::vector<int>& bodies, const Positions& x) {
  Eigen::VectorXd c(6 * bodies.size());
  for (size_t k = 0; k < bodies.size(); ++k) {
    const Body& body = model.bodies()[bodies[k]];
    const MomentumTarget PL = step_momentum(model.masses(), start.x, x, model.dt(), body.first_vertex,
                                            body.first_vertex + body.vertex_count);
    c.segment<3>(6 * k) = PL.linear;
    c.segment<3>(6 * k + 3) = PL.angular;
  }
  return c;
}

Eigen::MatrixXd ConstrainedImplicitEulerStepper::constraint_jacobian(const Model& model, const State& start,
                                                                     const std::vector<int>& bodies) {
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(6 * bodies.size(), 3 * model.vertex_count());
  for (size_t k = 0; k < bodies.size(); ++k) {
    const Body& body = model.bodies()[bodies[k]];
    for (int i = body.first_vertex; i < body.first_vertex + body.vertex_count; ++i) {
      const double m_dt = model.masses()[i] / model.dt();
      J.block<3, 3>(6 * k, 3 * i) = m_dt * Mat3::Identity();
      J.block<3, 3>(6 * k + 3, 3 * i) = m_dt * cross_matrix(start.x.row(i).transpose());
    }
  }
  return J;
}

ConstrainedImplicitEulerStepper::ConstrainedImplicitEulerStepper(ConstrainedOptions options)
    : options_(options), ie_(options.warm_start) {}

ConstrainedImplicitEulerStepper::~ConstrainedImplicitEulerStepper() = default;

void ConstrainedImplicitEulerStepper::bind(const Model& model) {
  if (bound_ != model.id()) {
    problem_ = std::make_unique<Problem>();
    problem_->step = std::make_unique<StepPotential>(model, model.dt());
    if (model.contact()) problem_->contact = model.contact()->make_momentum_step_contact(model);
    bound_ = model.id();
  }
}

void ConstrainedImplicitEulerStepper::do_prepare(const Model& model) {
  bind(model);
  try {
    nlp_solver_module();
  } catch (const std::runtime_error& e) {
    throw std::invalid_argument(e.what());  // the caller names the stepper
  }
}

void ConstrainedImplicitEulerStepper::do_step(const Model& model, const State& state, State* next,
                                              StepStats* stats) {
  bind(model);
  // 1. The implicit-Euler solution: the warm start (and the answer without free bodies).
  ie_.step(model, state, next);
  stats->iterations = ie_.last_stats().iterations;
  constrain(model, state, next, stats);
}

void ConstrainedImplicitEulerStepper::step_from(const Model& model, const State& state, const State& ie_solution,
                                                State* next) {
  bind(model);
  *next = ie_solution;
  StepStats stats;
  constrain(model, state, next, &stats);
}

void ConstrainedImplicitEulerStepper::constrain(const Model& model, const State& state, State* next,
                                                StepStats* stats) {
  const double dt = model.dt(), t_end = state.t + dt;
  std::vector<int> bodies;
  for (size_t b = 0; b < model.bodies().size(); ++b)
    if (!model.body_is_pinned(int(b), t_end)) bodies.push_back(int(b));
  constrained_ = !bodies.empty();
  violation_ = 0.0;
  if (!constrained_) return;

  // 2. Targets: the momentum of each free body's momentum step (pins, contact).
  const Positions x_m = momentum_step(model, state, problem_->contact.get());
  std::vector<double> targets;
  for (int b : bodies) {
    const Body& body = model.bodies()[b];
    const MomentumTarget PL =
        step_momentum(model.masses(), state.x, x_m, dt, body.first_vertex, body.first_vertex + body.vertex_count);
    targets.insert(targets.end(), {PL.linear.x(), PL.linear.y(), PL.linear.z(), PL.angular.x(), PL.angular.y(),
                                   PL.angular.z()});
  }

  // 3. Ipopt on the eq. 9 potential (inertia around the collision-free momentum step).
  problem_->step->update_pins(model, t_end);
  problem_->step->begin_step(state, t_end, ImplicitEulerStepper::momentum_step(model, state));
  const Positions warm = next->x;
  StepNlp nlp(&problem_->step->potential(), model, state, warm, warm, bodies, targets);
  NlpSolverOptions solver;
  solver.tolerance = options_.tolerance;
  solver.max_iterations = options_.max_iterations;
  solver.linear_solver = options_.linear_solver;
  solver.print_level = options_.print_level;
  const NlpSolverApi& ipopt = nlp_solver_module();  // loaded on the first constrained step
  const auto t0 = std::chrono::steady_clock::now();
  const NlpOutcome outcome = ipopt.solve(nlp, solver);
  stats->solve_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (!outcome.solved)
    throw SimulationError("ie-constrained: Ipopt stopped with status " + outcome.status + " at t = " +
                          std::to_string(state.t));
  stats->iterations += outcome.iterations;
  next->x = nlp.solution;
  next->v = (next->x - state.x) / dt;
  next->t = t_end;
  const Eigen::VectorXd c = constraints(model, state, bodies, next->x);
  for (int j = 0; j < c.size(); ++j) violation_ = std::max(violation_, std::abs(c[j] - targets[j]));
}

}  // namespace impulse
