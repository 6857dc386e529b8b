#pragma once
// The Pareto front of speed against error: the settings that no other setting
// beats on both (issue 23; `impulse compare`'s summary.json "pareto").
#include <cstddef>
#include <vector>

namespace impulse {

struct SpeedError {
  double ms;     ///< time per step (lower is better)
  double error;  ///< an error measure (lower is better)
};

/// Indices of the points on the front, in input order: i is on it when no j has
/// ms_j <= ms_i and error_j <= error_i with at least one strictly smaller. Points
/// with a non-finite coordinate are never on it, and beat none. Equal points are
/// all on the front.
std::vector<size_t> pareto_front(const std::vector<SpeedError>& points);

}  // namespace impulse
