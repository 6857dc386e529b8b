#include "neural/network_line_search.hpp"

#include <cmath>

#include "sim/model.hpp"

namespace impulse {
namespace {

std::vector<const Energy*> step_terms(const InertiaEnergy& inertia, const Model& model) {
  std::vector<const Energy*> terms{&inertia};
  for (const EnergyPtr& e : model.internal_energies()) terms.push_back(e.get());
  return terms;
}

}  // namespace

NetworkLineSearch::NetworkLineSearch(const Model& model)
    : inertia_(model.masses(), model.dt()),
      potential_(std::make_unique<Potential>(step_terms(inertia_, model), model.vertex_count())) {}

NetworkLineSearch::Point NetworkLineSearch::evaluate(double alpha) {
  trial_ = x_m_ + alpha * d_;
  ++evaluations_;
  const double phi = potential_->value(trial_);
  potential_->gradient(trial_, &gradient_);
  double slope = 0.0;
  for (int v = 0; v < d_.rows(); ++v) {
    const int f = potential_->free_dof(v);
    if (f >= 0) slope += gradient_.segment<3>(f).dot(d_.row(v).transpose());
  }
  return {alpha, phi, slope};
}

LineSearchOutcome NetworkLineSearch::search(const Positions& x_m, const std::vector<char>& pinned,
                                            Positions* x) {
  if (pinned != potential_->pinned()) potential_->set_pinned(pinned);
  inertia_.set_target(x_m);
  x_m_ = x_m;
  d_ = *x - x_m;
  evaluations_ = 0;
  const Point start = evaluate(0.0), network = evaluate(1.0);
  // A non-finite prediction is left as it is, for the stepper's own check to
  // report (never hidden behind the momentum step).
  if (!std::isfinite(network.phi) || !std::isfinite(network.slope)) return {1.0, evaluations_, network.phi, network.phi};
  Point best = network.phi <= start.phi ? network : start;
  auto keep = [&](const Point& p) {
    if (p.phi < best.phi) best = p;
  };
  const double tolerance = kSlopeTolerance * std::abs(start.slope);
  if (start.slope < 0.0 && std::abs(network.slope) > tolerance) {
    // Bracket: lo has phi' < 0, hi phi' > 0.
    Point lo = start, hi = network;
    while (hi.slope < 0.0 && hi.alpha < kMaxAlpha && evaluations_ < kMaxEvaluations) {
      lo = hi;
      hi = evaluate(std::min(2.0 * hi.alpha, kMaxAlpha));
      keep(hi);
    }
    // Regula falsi on phi' with the Illinois modification (the retained end's
    // slope halved when the same end is kept twice).
    double lo_slope = lo.slope, hi_slope = hi.slope;
    int kept_side = 0;
    while (hi.slope > 0.0 && evaluations_ < kMaxEvaluations) {
      const double alpha = lo.alpha - lo_slope * (hi.alpha - lo.alpha) / (hi_slope - lo_slope);
      const Point p = evaluate(alpha);
      keep(p);
      if (std::abs(p.slope) <= tolerance) break;
      if (p.slope < 0.0) {
        lo = p, lo_slope = p.slope;
        if (kept_side == 1) hi_slope *= 0.5;
        kept_side = 1;
      } else {
        hi = p, hi_slope = p.slope;
        if (kept_side == -1) lo_slope *= 0.5;
        kept_side = -1;
      }
    }
  }
  if (best.alpha != 1.0) *x = x_m + best.alpha * d_;
  return {best.alpha, evaluations_, network.phi, best.phi};
}

}  // namespace impulse
