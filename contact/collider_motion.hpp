#pragma once
// Kinematic motion of a rigid collider: its pose (rotation R, translation t,
// x_world = R x_local + t) as a function of time. Static, constant linear and
// angular velocity (about the collider's initial position), or keyframed with
// linear or smooth (C1, smoothstep-eased) interpolation of position and
// spherical-linear interpolation of rotation; held at the end keys outside the
// keyed interval.
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "sim/types.hpp"

namespace impulse {

struct RigidPose {
  Mat3 R = Mat3::Identity();
  Vec3 t = Vec3::Zero();
  Vec3 to_world(const Vec3& p) const { return R * p + t; }
  Vec3 to_local(const Vec3& p) const { return R.transpose() * (p - t); }
};

struct Keyframe {
  double time = 0.0;
  Vec3 position = Vec3::Zero();
  Eigen::Quaterniond rotation = Eigen::Quaterniond::Identity();
};

class ColliderMotion {
 public:
  enum class Kind { Static, ConstantVelocity, Keyframed };

  /// A fixed pose.
  static ColliderMotion fixed(const RigidPose& pose);
  /// Moves from `pose` at t = 0 with linear velocity v and angular velocity w
  /// (rad/s, about the collider's origin).
  static ColliderMotion constant_velocity(const RigidPose& pose, const Vec3& v, const Vec3& w);
  /// Keyframes in strictly increasing time; throws std::invalid_argument otherwise.
  static ColliderMotion keyframed(std::vector<Keyframe> keys, bool smooth);

  Kind kind() const { return kind_; }
  RigidPose pose(double t) const;
  /// Where the collider point under `p` at time t0 is at time t1.
  Vec3 carry(const Vec3& p, double t0, double t1) const {
    return pose(t1).to_world(pose(t0).to_local(p));
  }

 private:
  Kind kind_ = Kind::Static;
  RigidPose base_;
  Vec3 v_ = Vec3::Zero(), w_ = Vec3::Zero();
  std::vector<Keyframe> keys_;
  bool smooth_ = false;
};

}  // namespace impulse
