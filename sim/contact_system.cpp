#include "sim/contact_system.hpp"

namespace impulse {

double net_step_term_impulse(const std::vector<std::unique_ptr<StepTerm>>& terms, const Positions& x, double dt) {
  if (terms.empty()) return 0.0;
  Eigen::VectorXd g = Eigen::VectorXd::Zero(x.size());
  for (const auto& t : terms) g += t->energy().gradient(x);
  return dt * Eigen::Map<const Positions>(g.data(), x.rows(), 3).colwise().sum().norm();
}

}  // namespace impulse
