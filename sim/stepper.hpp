#pragma once
// The Stepper interface shared by the reference implicit-Euler stepper and the
// neural steppers. Drake habit: the public, non-virtual step() checks its
// preconditions and throws with a message; derived classes override do_step().
#include <stdexcept>
#include <string>
#include <vector>

#include "sim/model.hpp"
#include "sim/state.hpp"

namespace impulse {

/// What one step cost and how it ended.
/// One Newton iteration, as NewtonSolver records it (docs/physics.md).
struct NewtonIteration {
  double step_inf = 0.0;      ///< ||dx||_inf of the full Newton step (m)
  double gradient_inf = 0.0;  ///< ||grad Phi||_inf at the iterate before the step (N)
  double alpha = 0.0;         ///< step length accepted (0: none)
  double decrease = 0.0;      ///< Phi before - Phi after (J)
  bool exact = false;         ///< the exact (not SPD-projected) Hessian was used, unshifted
  double shift = 0.0;         ///< Shifted mode: lambda of H + lambda M/dt^2 (-1: projected)
  int halvings = 0;           ///< line-search halvings
  int factorizations = 0;     ///< numeric factorizations tried (Shifted: one per shift tried)
  int chord_steps = 0;        ///< Shifted: chord steps taken after the Newton step
};

/// Why an iterative step solve stopped.
enum class StopReason {
  None,        ///< not an iterative solve (network steppers) or not run
  Tolerance,   ///< ||dx||_inf / dt below tolerance * L
  Rounding,    ///< the step's predicted decrease is below the rounding error of Phi
               ///< (Potential::value_noise): the full step was taken and no line search
               ///< could tell a better point (converged to the precision of doubles)
  LineSearch,  ///< no decrease along a descent direction (not converged)
  Cap,         ///< the iteration cap (not converged)
  Fixed,       ///< a fixed iteration count (ie-qn's `iterations`) was run
  TimeLimit,   ///< NewtonOptions::time_limit_seconds ran out (not converged)
  Stalled,     ///< the Shifted mode's shift passed kStalledShift: its steps are too short to make
               ///< progress from here (not converged; docs/physics.md, "From the Armadillo's network states")
};
/// "tolerance", "rounding", "line_search", "cap", "fixed", "time_limit", "stalled" or "" (None).
const char* stop_reason_name(StopReason r);

/// Where a network step's time goes (ms; the neural steppers fill it, zero
/// otherwise). The network's own work is split by kind over all its layers and
/// passes (matmul + pointwise + gather_scatter; each kernel's wall time split
/// by the stage shares of a sample of its row blocks, neural/stage_times.hpp),
/// and per layer in layer_ms.
struct NeuralPhaseTimes {
  double momentum_step_ms = 0.0;  ///< x_m with pins and the first contact solve
  double features_ms = 0.0;       ///< input features and eq. 20's per-layer geometry
  double matmul_ms = 0.0;         ///< products of every MLP (neural/matrix_product.hpp), encoders and decoders included
  double pointwise_ms = 0.0;      ///< GELU, LayerNorm, residual adds
  double gather_scatter_ms = 0.0; ///< node rows to edges, messages to receivers, edge pooling
  double impulse_ms = 0.0;        ///< impulses from the decoded weights and the position update
  double line_search_ms = 0.0;    ///< the line search along each network prediction (line_search)
  double contact_ms = 0.0;        ///< the second contact solve(s) on the network's output
  double refine_ms = 0.0;         ///< refine_iterations of ie-qn
  double projection_ms = 0.0;     ///< velocities and their projection (eqs. 21-26)
  std::vector<double> layer_ms;   ///< each message-passing layer, decoding included, summed over passes
  double network_ms() const { return matmul_ms + pointwise_ms + gather_scatter_ms; }
};

/// The field `phase` of *times for a PhaseClock to add to, or null (not timed)
/// when times is null.
inline double* phase_slot(NeuralPhaseTimes* times, double NeuralPhaseTimes::*phase) {
  return times ? &(times->*phase) : nullptr;
}

struct StepStats {
  int iterations = 0;       ///< Newton iterations (IE) or message-passing layers (GNN)
  double residual = 0.0;    ///< final ||dx||_inf / dt (m/s) for Newton; 0 otherwise
  bool converged = true;    ///< false when Newton hit its cap or the line search failed
  StopReason stop_reason = StopReason::None;
  double total_ms = 0.0;
  double assembly_ms = 0.0;       ///< gradient + Hessian assembly (incl. SPD projection)
  double factorization_ms = 0.0;  ///< CHOLMOD numeric factorization
  double solve_ms = 0.0;          ///< triangular solves
  double line_search_ms = 0.0;
  double analysis_ms = 0.0;       ///< CHOLMOD symbolic analysis (when the pattern changed)
  double contact_impulse = 0.0;   ///< |net contact + friction impulse| of the step (N s)
  /// ||dx||_inf / dt of every Newton iteration (for convergence-rate checks).
  /// Capacity reserved up front.
  std::vector<double> residual_history;
  std::vector<NewtonIteration> newton_trace;  ///< per iteration (IE only)
  NeuralPhaseTimes neural;  ///< network steppers only
};

/// A step that could not be completed (non-finite state, solver failure).
class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Stepper {
 public:
  virtual ~Stepper() = default;
  virtual std::string name() const = 0;

  /// Advances `state` by model.dt() into `next` (which may not alias `state`).
  /// Throws std::invalid_argument for bad input and SimulationError when the
  /// result is not finite.
  void step(const Model& model, const State& state, State* next);
  /// Binds the stepper to a model ahead of the first step (optional: step()
  /// does it too). Throws std::invalid_argument when the stepper cannot run
  /// this model (e.g. network weights for another kind of body).
  void prepare(const Model& model) { do_prepare(model); }
  const StepStats& last_stats() const { return stats_; }

 protected:
  virtual void do_step(const Model& model, const State& state, State* next, StepStats* stats) = 0;
  virtual void do_prepare(const Model& model) {}

 private:
  StepStats stats_;
};

}  // namespace impulse
