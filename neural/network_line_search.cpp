#include "neural/network_line_search.hpp"

#include <cmath>

#include "sim/model.hpp"

namespace impulse {

NetworkLineSearch::NetworkLineSearch(const Model& model, double slope_tolerance, int max_evaluations)
    : slope_tolerance_(slope_tolerance),
      max_evaluations_(max_evaluations),
      masses_(model.masses()),
      dt_(model.dt()) {
  for (const EnergyPtr& e : model.internal_energies()) {
    energies_.push_back(e.get());
    values_.emplace_back(e->stencil_count());
    slopes_.emplace_back(e->stencil_count());
    end_values_.emplace_back(e->stencil_count());
    end_slopes_.emplace_back(e->stencil_count());
  }
}

NetworkLineSearch::Point NetworkLineSearch::sum(double alpha, const std::vector<std::vector<double>>& values,
                                                const std::vector<std::vector<double>>& slopes) const {
  double phi = 0.5 * alpha * alpha * inertia_curvature_, slope = alpha * inertia_curvature_;
  for (size_t t = 0; t < energies_.size(); ++t) {
    for (size_t st = 0; st < values[t].size(); ++st) {  // serial: the same sum for any thread count
      phi += values[t][st];
      slope += slopes[t][st];
    }
  }
  return {alpha, phi, slope};
}

NetworkLineSearch::Point NetworkLineSearch::evaluate(double alpha) {
  trial_ = x_m_ + alpha * d_;
  ++evaluations_;
  for (size_t t = 0; t < energies_.size(); ++t)
    energies_[t]->evaluate_values_and_slopes(trial_, d_, values_[t].data(), slopes_[t].data());
  return sum(alpha, values_, slopes_);
}

std::pair<NetworkLineSearch::Point, NetworkLineSearch::Point> NetworkLineSearch::evaluate_both_ends() {
  evaluations_ += 2;
  for (size_t t = 0; t < energies_.size(); ++t)
    energies_[t]->evaluate_values_and_slopes_at_both_ends(x_m_, d_, values_[t].data(), slopes_[t].data(),
                                                          end_values_[t].data(), end_slopes_[t].data());
  return {sum(0.0, values_, slopes_), sum(1.0, end_values_, end_slopes_)};
}

LineSearchOutcome NetworkLineSearch::search(const Positions& x_m, Positions* x) {
  x_m_ = x_m;
  d_ = *x - x_m;
  inertia_curvature_ = (masses_.array() * d_.rowwise().squaredNorm().array()).sum() / (dt_ * dt_);
  evaluations_ = 0;
  const auto [start, network] = evaluate_both_ends();
  // A non-finite prediction is left as it is, for the stepper's own check to
  // report (never hidden behind the momentum step).
  if (!std::isfinite(network.phi) || !std::isfinite(network.slope)) return {1.0, evaluations_, network.phi, network.phi};
  Point best = network.phi <= start.phi ? network : start;
  auto keep = [&](const Point& p) {
    if (p.phi < best.phi) best = p;
  };
  const double tolerance = slope_tolerance_ * std::abs(start.slope);
  if (start.slope < 0.0 && std::abs(network.slope) > tolerance) {
    // Bracket: lo has phi' < 0, hi phi' > 0.
    Point lo = start, hi = network;
    while (hi.slope < 0.0 && hi.alpha < kMaxAlpha && evaluations_ < max_evaluations_) {
      lo = hi;
      hi = evaluate(std::min(2.0 * hi.alpha, kMaxAlpha));
      keep(hi);
    }
    // Regula falsi on phi' with the Illinois modification (the retained end's
    // slope halved when the same end is kept twice).
    double lo_slope = lo.slope, hi_slope = hi.slope;
    int kept_side = 0;
    while (hi.slope > 0.0 && evaluations_ < max_evaluations_) {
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
