#pragma once
// Whether a rest-anchored MomentumGNN's inputs at a state are bitwise its rest
// inputs, decided from the raw geometry without building them (skip_at_rest,
// docs/neural.md "Skipping the network at rest").
//
// The exact test builds every input the network would read (strains, dihedral
// deviations, volume ratios, normalized into floats) and compares them with the
// rest pass's bit for bit. A normalized input N(v) = (float(v) - mean) / std
// is a composition of monotone roundings, so the raw values that give the rest
// input's bits form an interval [lo, hi] around the rest value (0 for strains
// and dihedral deviations, 1 for volume ratios), found once per weights by
// bisection over the doubles (rest_preimage). With trained means (strains
// about 3e-3) the interval is about 1e-10 wide, while a rigidly moving rest
// mesh has rounding-size strains (1e-14 at 5 m from the origin).
//
// RestInputTest::holds then needs no normalization, no square root per edge
// and no atan2 per hinge, only bounds that imply the exact values lie in
// their intervals, each with half the interval as margin for rounding:
//   strain: l/L - 1 in [lo/2, hi/2]  <=  |d|^2 in [(L (1 + lo/2))^2, (L (1 + hi/2))^2];
//           (q - 1 is exact for q in [0.5, 2], Sterbenz)
//   hinge:  theta - theta_rest in (-kappa, kappa), kappa = min(-lo, hi) / 2
//           <=  (y', x') = (y, x) rotated by -theta_rest has x' > eps and
//           |y'| + eps <= kappa (x' - eps), eps = 16 u (|x| + |y|)
//           (atan2(y', x') <= |y'| / x', and the atan2 the stepper uses,
//           libmvec's, is within 4 ulp of it; eps covers the rotation's
//           rounding; a degenerate hinge's deviation is 0, inside by construction);
//   volume ratio: every tet's J = V / V_rest in the halved interval around 1.
// It is sufficient, not necessary: false means "build the inputs and compare"
// (the exact test), so a step it accepts is bit for bit the step the exact
// test accepts (tests/neural/test_rest_input_test.cpp checks both on states
// at and around the thresholds).
#include <vector>

#include "neural/mesh_graph.hpp"
#include "neural/network_weights.hpp"

namespace impulse {

/// The doubles v with normalized_edge_feature(w, v, column) bitwise that of
/// rest_value, [lo, hi] (lo <= rest_value <= hi), searched at most 0.25 from
/// rest_value. usable is false where the rest value normalizes to a zero (the
/// sign of a zero would then depend on the side v lies on).
struct RestPreimage {
  double lo = 0, hi = 0;
  bool usable = false;
  /// The smaller distance from the rest value to an end.
  double half_width(double rest_value) const;
};

RestPreimage rest_preimage(const NetworkWeights& w, int column, double rest_value);

class RestInputTest {
 public:
  RestInputTest(const MeshGraph& g, const NetworkWeights& w);
  /// True only if every input the network reads at the momentum step x_m
  /// (step start x_start) is bitwise its rest input; false may also mean
  /// "too close to a threshold to tell".
  bool holds(const Positions& x_m, const Positions& x_start) const;

 private:
  /// Every edge's squared length in its [lo, hi] bounds.
  bool squared_lengths_within(const Positions& x, const std::vector<double>& lo,
                              const std::vector<double>& hi) const;
  bool hinges_within(const Positions& x) const;
  bool volume_ratios_within(const Positions& x) const;

  const MeshGraph& g_;
  bool usable_ = false;
  bool shell_ = false, volume_ratio_ = false;
  std::vector<double> strain_m_lo_, strain_m_hi_;  ///< per edge, squared lengths (m^2)
  std::vector<double> strain_n_lo_, strain_n_hi_;
  double kappa_ = 0;                               ///< the hinges' bound on |theta - theta_rest| (rad)
  std::vector<double> rest_cos_, rest_sin_;        ///< per hinge
  double ratio_lo_ = 1, ratio_hi_ = 1;
};

}  // namespace impulse
