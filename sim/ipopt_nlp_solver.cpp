// impulse_nlp_solver.so: Ipopt on an EqualityConstrainedNlp (sim/nlp_solver.hpp).
#include <IpIpoptApplication.hpp>
#include <IpSolveStatistics.hpp>
#include <IpTNLP.hpp>

#include "sim/nlp_solver.hpp"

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

/// Ipopt's view of the problem: unbounded variables, equality constraints.
class Adapter final : public Ipopt::TNLP {
 public:
  explicit Adapter(EqualityConstrainedNlp& p) : p_(p) {}

  bool get_nlp_info(Index& n, Index& m, Index& nnz_jac, Index& nnz_h, IndexStyleEnum& style) override {
    n = p_.variables();
    m = p_.constraints();
    nnz_jac = p_.jacobian_nonzeros();
    nnz_h = p_.hessian_nonzeros();
    style = C_STYLE;
    return true;
  }

  bool get_bounds_info(Index n, Number* xl, Number* xu, Index m, Number* gl, Number* gu) override {
    for (Index i = 0; i < n; ++i) {
      xl[i] = -1e19;
      xu[i] = 1e19;
    }
    for (Index j = 0; j < m; ++j) gl[j] = gu[j] = p_.target(j);
    return true;
  }

  bool get_starting_point(Index, bool init_x, Number* x, bool, Number*, Number*, Index, bool, Number*) override {
    if (!init_x) return false;
    p_.starting_point(x);
    return true;
  }

  bool eval_f(Index, const Number* x, bool, Number& f) override { return p_.objective(x, &f); }

  bool eval_grad_f(Index, const Number* x, bool, Number* g) override {
    p_.objective_gradient(x, g);
    return true;
  }

  bool eval_g(Index, const Number* x, bool, Index, Number* g) override {
    p_.constraint_values(x, g);
    return true;
  }

  bool eval_jac_g(Index, const Number*, bool, Index, Index, Index* rows, Index* cols, Number* values) override {
    p_.constraint_jacobian(rows, cols, values);
    return true;
  }

  bool eval_h(Index, const Number* x, bool, Number obj_factor, Index, const Number*, bool, Index, Index* rows,
              Index* cols, Number* values) override {
    p_.objective_hessian(x, obj_factor, rows, cols, values);
    return true;
  }

  void finalize_solution(Ipopt::SolverReturn, Index, const Number* x, const Number*, const Number*, Index,
                         const Number*, const Number*, Number, const Ipopt::IpoptData*,
                         Ipopt::IpoptCalculatedQuantities*) override {
    p_.finish(x);
  }

 private:
  EqualityConstrainedNlp& p_;
};

NlpOutcome solve(EqualityConstrainedNlp& problem, const NlpSolverOptions& options) {
  Ipopt::SmartPtr<Adapter> nlp = new Adapter(problem);
  Ipopt::SmartPtr<Ipopt::IpoptApplication> app = IpoptApplicationFactory();
  app->Options()->SetNumericValue("tol", options.tolerance);
  app->Options()->SetIntegerValue("max_iter", options.max_iterations);
  app->Options()->SetStringValue("linear_solver", options.linear_solver);
  app->Options()->SetIntegerValue("print_level", options.print_level);
  app->Options()->SetStringValue("sb", "yes");  // no banner
  app->Options()->SetStringValue("mu_strategy", "adaptive");
  app->Options()->SetStringValue("hessian_constant", "no");
  app->Options()->SetStringValue("jac_c_constant", "yes");
  app->Options()->SetStringValue("warm_start_init_point", "yes");
  Ipopt::ApplicationReturnStatus status = app->Initialize();
  if (status == Ipopt::Solve_Succeeded) status = app->OptimizeTNLP(nlp);
  NlpOutcome out;
  out.solved = status == Ipopt::Solve_Succeeded || status == Ipopt::Solved_To_Acceptable_Level;
  out.status = status_name(status);
  if (Ipopt::IsValid(app->Statistics())) out.iterations = app->Statistics()->IterationCount();
  return out;
}

const NlpSolverApi kApi{kNlpSolverApiVersion, int(sizeof(NlpSolverApi)), &solve};

}  // namespace
}  // namespace impulse

extern "C" __attribute__((visibility("default"))) const impulse::NlpSolverApi* impulse_nlp_solver_api() {
  return &impulse::kApi;
}
