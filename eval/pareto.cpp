#include "eval/pareto.hpp"

#include <cmath>

namespace impulse {
namespace {

bool finite(const SpeedError& p) { return std::isfinite(p.ms) && std::isfinite(p.error); }

bool beats(const SpeedError& a, const SpeedError& b) {
  return a.ms <= b.ms && a.error <= b.error && (a.ms < b.ms || a.error < b.error);
}

}  // namespace

std::vector<size_t> pareto_front(const std::vector<SpeedError>& points) {
  std::vector<size_t> front;
  for (size_t i = 0; i < points.size(); ++i) {
    if (!finite(points[i])) continue;
    bool beaten = false;
    for (size_t j = 0; j < points.size() && !beaten; ++j) beaten = j != i && finite(points[j]) && beats(points[j], points[i]);
    if (!beaten) front.push_back(i);
  }
  return front;
}

}  // namespace impulse
