#include "sim/constrained_implicit_euler_stepper.hpp"

#include <chrono>
#include <cstdio>

#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "sim/contact_system.hpp"
#include "sim/body_momentum.hpp"
#include "sim/momentum_step.hpp"
#include "sim/potential.hpp"
#include "sim/step_potential.hpp"

namespace impulse {
namespace {

using Ipopt::Index;
using Ipopt::Number;

const char* status_name(Ipopt::ApplicationReturnStatus s) {
  switch (s) {
    case Ipopt::Solve_Succeeded: return "Solve_Succeeded";
    case Ipopt::Solved_To_Acceptable_Level: return "Solved_To_Acceptable_Level";
    case Ipopt::Infeasible_Problem_Detected: return "Infeasible_Problem_Detected";
    case Ipopt::Search_Direction_Becomes_Too_Small: return "Search_Direction_Becomes_Too_Small";
    case Ipopt::Diverging_Iterates: return "Diverging_Iterates";
    case Ipopt::User_Requested_Stop: return "User_Requested_Stop";
    case Ipopt::Feasible_Point_Found: return "Feasible_Point_Found";
    case Ipopt::Maximum_Iterations_Exceeded: return "Maximum_Iterations_Exceeded";
    case Ipopt::Restoration_Failed: return "Restoration_Failed";
    case Ipopt::Error_In_Step_Computation: return "Error_In_Step_Computation";
    case Ipopt::Maximum_CpuTime_Exceeded: return "Maximum_CpuTime_Exceeded";
    case Ipopt::Not_Enough_Degrees_Of_Freedom: return "Not_Enough_Degrees_Of_Freedom";
    case Ipopt::Invalid_Problem_Definition: return "Invalid_Problem_Definition";
    case Ipopt::Invalid_Option: return "Invalid_Option";
    case Ipopt::Invalid_Number_Detected: return "Invalid_Number_Detected";
    default: return "Ipopt_Internal_Error";
  }
}

/// The NLP over the free DOFs of one step.
class StepNlp final : public Ipopt::TNLP {
 public:
  StepNlp(Potential* potential, const Model& model, const State& start, const Positions& base,
          const Positions& x_warm, const std::vector<int>& bodies, const std::vector<double>& targets)
      : pot_(potential), model_(model), start_(start), base_(base), warm_(x_warm), bodies_(bodies),
        targets_(targets) {}

  Positions solution;
  Ipopt::SolverReturn solver_status = Ipopt::INTERNAL_ERROR;

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = pot_->free_dof_count();
    m = 6 * Index(bodies_.size());
    nnz_jac = 0;
    for (int b : bodies_) nnz_jac += 3 * free_vertices(b) + 6 * free_vertices(b);  // P: 3 per vertex; L: 6 per vertex
    nnz_h = pot_->pattern().nonzeros();
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = -1e19;
      xu[i] = 1e19;
    }
    for (Index j = 0; j < m; ++j) gl[j] = gu[j] = targets_[j];
    return true;
  }

  bool get_starting_point(Index n, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (!init_x) return false;
    for (int v = 0; v < model_.vertex_count(); ++v) {
      const int f = pot_->free_dof(v);
      if (f >= 0)
        for (int c = 0; c < 3; ++c) x[f + c] = warm_(v, c);
    }
    return true;
  }

  bool eval_f(Index n, const Number* x, bool, Number& f) override {
    f = pot_->value(positions(x));
    return std::isfinite(f);
  }

  bool eval_grad_f(Index n, const Number* x, bool, Number* g) override {
    derivatives(x);
    for (Index i = 0; i < n; ++i) g[i] = grad_[i];
    return true;
  }

  bool eval_g(Index n, const Number* x, bool, Index m, Number* g) override {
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
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols, Number* values) override {
    Index k = 0;
    for (size_t b = 0; b < bodies_.size(); ++b) {
      const Body& body = model_.bodies()[bodies_[b]];
      for (int i = body.first_vertex; i < body.first_vertex + body.vertex_count; ++i) {
        const int f = pot_->free_dof(i);
        if (f < 0) continue;
        const double m_dt = model_.masses()[i] / model_.dt();
        const Vec3 xn = start_.x.row(i).transpose();
        // dP/dx_i = m/dt I.
        for (int c = 0; c < 3; ++c, ++k) {
          if (rows) {
            rows[k] = Index(6 * b + c);
            cols[k] = f + c;
          } else {
            values[k] = m_dt;
          }
        }
        // dL/dx_i = m/dt [x_n,i]_x (off-diagonal entries only).
        const Mat3 X = m_dt * cross_matrix(xn);
        const int pairs[6][2] = {{0, 1}, {0, 2}, {1, 0}, {1, 2}, {2, 0}, {2, 1}};
        for (const auto& rc : pairs) {
          if (rows) {
            rows[k] = Index(6 * b + 3 + rc[0]);
            cols[k] = f + rc[1];
          } else {
            values[k] = X(rc[0], rc[1]);
          }
          ++k;
        }
      }
    }
    return true;
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number*, bool, Index,
              Index* rows, Index* cols, Number* values) override {
    const UpperPattern& p = pot_->pattern();
    if (rows) {  // lower triangle: (row, col) of our upper pattern transposed
      Index k = 0;
      for (int c = 0; c < p.n; ++c)
        for (int q = p.col_ptr[c]; q < p.col_ptr[c + 1]; ++q, ++k) {
          rows[k] = c;
          cols[k] = p.row_idx[q];
        }
      return true;
    }
    derivatives(x);
    for (size_t k = 0; k < hess_.size(); ++k) values[k] = obj_factor * hess_[k];
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn status, Index n, const Number* x, const Number*, const Number*,
                         Index, const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    solver_status = status;
    solution = positions(x);
  }

 private:
  int free_vertices(int b) const {
    const Body& body = model_.bodies()[b];
    int n = 0;
    for (int i = body.first_vertex; i < body.first_vertex + body.vertex_count; ++i) n += pot_->free_dof(i) >= 0;
    return n;
  }

  Positions positions(const Number* x) const {
    Positions p = base_;
    for (int v = 0; v < model_.vertex_count(); ++v) {
      const int f = pot_->free_dof(v);
      if (f >= 0)
        for (int c = 0; c < 3; ++c) p(v, c) = x[f + c];
    }
    return p;
  }

  void derivatives(const Number* x) {
    const Index n = pot_->free_dof_count();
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
  Ipopt::SmartPtr<StepNlp> nlp = new StepNlp(&problem_->step->potential(), model, state, warm, warm, bodies, targets);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", options_.tolerance);
  app->Options()->SetIntegerValue("max_iter", options_.max_iterations);
  app->Options()->SetStringValue("linear_solver", options_.linear_solver);
  app->Options()->SetIntegerValue("print_level", options_.print_level);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetStringValue("hessian_constant", "no");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("warm_start_init_point", "yes");
  const auto t0 = std::chrono::steady_clock::now();
  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(nlp);
  stats->solve_ms += std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  if (status != Ipopt::Solve_Succeeded && status != Ipopt::Solved_To_Acceptable_Level)
    throw SimulationError("ie-constrained: Ipopt stopped with status " + std::string(status_name(status)) +
                          " at t = " + std::to_string(state.t));
  if (Ipopt::IsValid(app->Statistics())) stats->iterations += app->Statistics()->IterationCount();
  next->x = nlp->solution;
  next->v = (next->x - state.x) / dt;
  next->t = t_end;
  const Eigen::VectorXd c = constraints(model, state, bodies, next->x);
  for (int j = 0; j < c.size(); ++j) violation_ = std::max(violation_, std::abs(c[j] - targets[j]));
}

}  // namespace impulse
