#pragma once
// A rigid, kinematic collider: a shape in its local frame, a motion giving its
// pose over time, and a Coulomb friction coefficient.
#include <memory>
#include <string>

#include "contact/collider_motion.hpp"
#include "contact/shapes.hpp"

namespace impulse {

class Collider {
 public:
  Collider(std::string name, std::shared_ptr<const Shape> shape, ColliderMotion motion,
           double friction)
      : name_(std::move(name)), shape_(std::move(shape)), motion_(std::move(motion)),
        friction_(friction) {}

  const std::string& name() const { return name_; }
  const Shape& shape() const { return *shape_; }
  const ColliderMotion& motion() const { return motion_; }
  double friction() const { return friction_; }

  /// Signed distance, gradient and Hessian at world point p at time t.
  DistanceSample sample(const Vec3& p, double t) const {
    const RigidPose pose = motion_.pose(t);
    DistanceSample s = shape_->sample(pose.to_local(p));
    s.gradient = pose.R * s.gradient;
    s.hessian = pose.R * s.hessian * pose.R.transpose();
    return s;
  }

 private:
  std::string name_;
  std::shared_ptr<const Shape> shape_;
  ColliderMotion motion_;
  double friction_;
};

}  // namespace impulse
