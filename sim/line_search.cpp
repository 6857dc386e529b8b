#include "sim/line_search.hpp"

#include <cmath>

namespace impulse {

LineSearchResult backtracking_line_search(Potential* potential, const Positions& x, const Eigen::VectorXd& d,
                                          double phi, double slope, double noise, double armijo,
                                          int max_halvings, Positions* trial,
                                          std::vector<std::vector<char>>* inverted_before) {
  potential->mark_inverted(x, inverted_before);
  LineSearchResult r;
  double alpha = 1.0;
  for (int ls = 0; ls < max_halvings; ++ls, alpha *= 0.5) {
    r.halvings = ls;
    potential->apply_step(x, d, alpha, trial);
    const double phi_trial = potential->value(*trial);
    if (!std::isfinite(phi_trial)) continue;
    if (phi_trial > phi + armijo * alpha * slope + noise) continue;
    if (potential->steps_into_inversion(*trial, *inverted_before)) continue;
    r.accepted = true;
    r.alpha = alpha;
    r.phi = phi_trial;
    return r;
  }
  return r;
}

bool below_rounding(double predicted_decrease, double noise, bool accepted,
                    const std::vector<double>& residual_history) {
  if (!(predicted_decrease < noise)) return false;
  const size_t k = residual_history.size();
  return !accepted || k < 2 || residual_history[k - 1] > 0.5 * residual_history[k - 2];
}

}  // namespace impulse
