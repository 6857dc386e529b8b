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
// nearly quadratic along one direction). The returned point is the best one
// evaluated, so phi(alpha*) <= min(phi(0), phi(1)): never worse than the
// network alone, nor than the momentum step (optimality gap <= 1).
//
// Momentum: alpha scales every impulse of the prediction, so MomentumGNN's
// pairwise, central impulses stay pairwise and central and the step keeps its
// linear and angular momentum (the velocity projection follows as before).
#include <memory>
#include <vector>

#include "sim/inertia_energy.hpp"
#include "sim/potential.hpp"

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
  /// Stop once |phi'(alpha)| <= kSlopeTolerance |phi'(0)|.
  static constexpr double kSlopeTolerance = 1e-3;
  static constexpr int kMaxEvaluations = 8;

  explicit NetworkLineSearch(const Model& model);
  /// Moves *x (the network's prediction from x_m; pinned vertices equal in both)
  /// to the best point found on the ray x_m + alpha (x - x_m).
  LineSearchOutcome search(const Positions& x_m, const std::vector<char>& pinned, Positions* x);

 private:
  struct Point {
    double alpha, phi, slope;
  };
  Point evaluate(double alpha);

  InertiaEnergy inertia_;
  std::unique_ptr<Potential> potential_;
  Positions x_m_, d_, trial_;
  Eigen::VectorXd gradient_;
  int evaluations_ = 0;
};

}  // namespace impulse
