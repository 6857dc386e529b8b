#pragma once
// Momentum drift against its expected value (docs/design.md, Metrics): the linear
// momentum P should follow P_0 + t M g and the angular momentum L about the
// centre of mass stay L_0, when nothing else exchanges momentum with the
// bodies (no pins, no contact). Drift is reported absolute and relative to
// M R / dt (linear) and M R^2 / dt (angular), M the total mass and R the
// bounding radius of the rest shape about its centre of mass.
#include "sim/model.hpp"

namespace impulse {

struct MomentumDrift {
  bool applicable = false;      ///< false when pins (or contact) exchange momentum
  double linear_scale = 0.0;    ///< M R / dt (kg m/s)
  double angular_scale = 0.0;   ///< M R^2 / dt (kg m^2/s)
  double max_linear_abs = 0.0, max_angular_abs = 0.0;
  double max_linear_rel() const { return linear_scale > 0 ? max_linear_abs / linear_scale : 0; }
  double max_angular_rel() const { return angular_scale > 0 ? max_angular_abs / angular_scale : 0; }
};

class MomentumDriftTracker {
 public:
  /// `exchanges_momentum`: the scene has pins or colliders.
  MomentumDriftTracker(const Model& model, const State& initial, bool exchanges_momentum);
  void add(const State& state);
  const MomentumDrift& drift() const { return drift_; }

 private:
  const Model& model_;
  Vec3 p0_, L0_;
  double t0_;
  MomentumDrift drift_;
};

}  // namespace impulse
