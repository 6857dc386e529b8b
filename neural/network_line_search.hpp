#pragma once
// Exact line search along the network's step (docs/neural.md, "Line search
// along the network's step"). The network predicts x_net for the step whose
// implicit-Euler solution minimizes its step potential (paper eq. 9, without
// contact: contact acts before and after the network)
//   Phi(x) = 1/(2 dt^2) ||x - x_m||_M^2 + E_int(x).
// Its prediction is a direction d = x_net - x_m from the momentum step, and
// the best point on that ray is cheap to find:
//   alpha* = argmin_{0 <= alpha <= alpha_max} phi(alpha),  phi(alpha) = Phi(x_m + alpha d),
//   phi'(alpha) = grad Phi(x_m + alpha d) . d.
// phi'(0) < 0 unless d is uphill from x_m; the minimizer is bracketed by
// doubling alpha from 1 while phi' < 0, then found by regula falsi with the
// Illinois modification on phi' (a few gradient evaluations: the potential is
// nearly quadratic along one direction: 2.6-2.9 evaluations on average). The returned point is the best one
// evaluated, so phi(alpha*) <= min(phi(0), phi(1)): never worse than the
// network alone, nor than the momentum step (optimality gap <= 1).
//
// Momentum: alpha scales every impulse of the prediction, so MomentumGNN's
// pairwise, central impulses stay pairwise and central and the step keeps its
// linear and angular momentum (the velocity projection follows as before).
#include <memory>
#include <utility>
#include <vector>

#include "sim/energy.hpp"

namespace impulse {

class Model;

struct LineSearchOutcome {
  double alpha = 1.0;     ///< the step length taken (1: the network's own prediction)
  int evaluations = 0;    ///< potential gradients evaluated
  double phi_network = 0; ///< Phi at the network's prediction (J)
  double phi = 0;         ///< Phi at the point returned (J)
};

class NetworkLineSearch {
 public:
  static constexpr double kMaxAlpha = 4.0;
  /// Stop once |phi'(alpha)| <= slope_tolerance |phi'(0)|. On a quadratic
  /// phi that puts alpha within 10 % of alpha*, and phi(alpha) - phi(alpha*)
  /// within 1 % of the decrease phi(0) - phi(alpha*). Measured on 64 held-out
  /// states each of solids and cloth with the shipped networks: the same
  /// median and p90 gaps as 1e-3 (to 4 digits), 2.9 and 2.6 evaluations on
  /// average instead of 3.1 and 3.9 (docs/training.md, "The line search").
  static constexpr double kSlopeTolerance = 0.1;
  static constexpr int kMaxEvaluations = 8;

  explicit NetworkLineSearch(const Model& model, double slope_tolerance = kSlopeTolerance,
                             int max_evaluations = kMaxEvaluations);
  /// Moves *x (the network's prediction from x_m; pinned vertices equal in
  /// both, so the ray leaves them where they are) to the best point found on
  /// the ray x_m + alpha (x - x_m).
  LineSearchOutcome search(const Positions& x_m, Positions* x);
  int vertex_count() const { return int(masses_.size()); }

 private:
  struct Point {
    double alpha, phi, slope;
  };
  Point evaluate(double alpha);
  /// evaluate(0.0) and evaluate(1.0), bitwise, in one pass over the stencils.
  std::pair<Point, Point> evaluate_both_ends();
  /// phi and phi' from per-stencil values and slopes, summed in stencil order.
  Point sum(double alpha, const std::vector<std::vector<double>>& values,
            const std::vector<std::vector<double>>& slopes) const;

  double slope_tolerance_;
  int max_evaluations_;
  // phi(alpha) = alpha^2 / 2 ||d||_M^2 / dt^2 + E_int(x_m + alpha d): the
  // inertia part in closed form, the internal energies per stencil, their
  // gradients dotted with d stencil by stencil (no assembled gradient).
  std::vector<const Energy*> energies_;
  Eigen::VectorXd masses_;
  double dt_;
  std::vector<std::vector<double>> values_, slopes_;  // per energy, per stencil
  std::vector<std::vector<double>> end_values_, end_slopes_;  // the same at alpha = 1
  Positions x_m_, d_, trial_;
  double inertia_curvature_ = 0;  // ||d||_M^2 / dt^2
  int evaluations_ = 0;
};

}  // namespace impulse
