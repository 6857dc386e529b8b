#pragma once
// The nonlinear-program solver behind `ie-constrained`, as a module: Ipopt
// [Waechter and Biegler 2006] and the libraries under it (MUMPS, Scotch,
// METIS, gfortran) live in impulse_nlp_solver.so (sim/ipopt_nlp_solver.cpp),
// which a process opens (dlopen) on its first constrained step. Bound at the
// program's start they cost every process about 6 ms (a program that links
// only libipopt: 10.5 ms against 4.5; docs/performance.md, "OpenVDB as a
// module"), also the processes that never take such a step. Like the mesher
// and level-set modules it is built with its callers from one tree, so the
// table passes C++ types, and a module of another build is refused.
//
// The problem is stated without Ipopt's types: an objective f(x) over n
// variables with m equality constraints g(x) = target, a sparse Jacobian of g
// and a sparse Hessian of f (lower triangle), in C-style (0-based) indices.
#include <string>

namespace impulse {

class EqualityConstrainedNlp {
 public:
  virtual ~EqualityConstrainedNlp() = default;
  virtual int variables() const = 0;
  virtual int constraints() const = 0;
  virtual int jacobian_nonzeros() const = 0;
  virtual int hessian_nonzeros() const = 0;
  /// g_j(x) = target(j) for every constraint j.
  virtual double target(int j) const = 0;
  virtual void starting_point(double* x) const = 0;
  /// f(x); false where it is not finite.
  virtual bool objective(const double* x, double* f) = 0;
  virtual void objective_gradient(const double* x, double* gradient) = 0;
  virtual void constraint_values(const double* x, double* g) = 0;
  /// The Jacobian of g: its structure (rows, cols) when values is null, else
  /// its values in that order (constant in x here).
  virtual void constraint_jacobian(int* rows, int* cols, double* values) = 0;
  /// factor * the Hessian of f at x, lower triangle: the structure (rows,
  /// cols) when values is null (x unused), else the values in that order.
  virtual void objective_hessian(const double* x, double factor, int* rows, int* cols, double* values) = 0;
  /// The solver's final point.
  virtual void finish(const double* x) = 0;
};

struct NlpSolverOptions {
  double tolerance = 1e-10;  ///< Ipopt `tol`
  int max_iterations = 200;  ///< Ipopt `max_iter`
  std::string linear_solver = "mumps";
  int print_level = 0;  ///< Ipopt's output (0: none)
};

struct NlpOutcome {
  bool solved = false;  ///< Solve_Succeeded or Solved_To_Acceptable_Level
  std::string status;   ///< Ipopt's ApplicationReturnStatus by name
  int iterations = 0;
};

struct NlpSolverApi {
  int version;      ///< kNlpSolverApiVersion of the build that made the module
  int struct_size;  ///< sizeof(NlpSolverApi) there
  /// Ipopt from problem.starting_point (warm-started, exact Hessian); calls
  /// problem.finish with its last point.
  NlpOutcome (*solve)(EqualityConstrainedNlp& problem, const NlpSolverOptions& options);
};

inline constexpr int kNlpSolverApiVersion = 1;

/// The module's entry point: `extern "C" const NlpSolverApi* impulse_nlp_solver_api()`.
inline constexpr const char* kNlpSolverEntryPoint = "impulse_nlp_solver_api";

/// The loaded module's table, loading it on the first call (thread-safe;
/// sim/nlp_solver_module.cpp). Throws std::runtime_error saying where the
/// module was looked for, or why it could not be loaded.
const NlpSolverApi& nlp_solver_module();

/// Whether this process has loaded the module (for the tests).
bool nlp_solver_module_loaded();

}  // namespace impulse
