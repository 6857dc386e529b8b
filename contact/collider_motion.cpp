#include "contact/collider_motion.hpp"

#include <algorithm>

namespace impulse {

ColliderMotion ColliderMotion::fixed(const RigidPose& pose) {
  ColliderMotion m;
  m.base_ = pose;
  return m;
}

ColliderMotion ColliderMotion::constant_velocity(const RigidPose& pose, const Vec3& v, const Vec3& w) {
  ColliderMotion m;
  m.kind_ = Kind::ConstantVelocity;
  m.base_ = pose;
  m.v_ = v;
  m.w_ = w;
  return m;
}

ColliderMotion ColliderMotion::keyframed(std::vector<Keyframe> keys, bool smooth) {
  if (keys.empty()) throw std::invalid_argument("a keyframed motion needs at least one keyframe");
  for (size_t k = 1; k < keys.size(); ++k)
    if (!(keys[k].time > keys[k - 1].time))
      throw std::invalid_argument("keyframe " + std::to_string(k) + " (t = " +
                                  std::to_string(keys[k].time) + ") is not after keyframe " +
                                  std::to_string(k - 1) + " (t = " +
                                  std::to_string(keys[k - 1].time) + "); keyframes must be in "
                                  "increasing time order");
  ColliderMotion m;
  m.kind_ = Kind::Keyframed;
  m.keys_ = std::move(keys);
  for (auto& k : m.keys_) k.rotation.normalize();
  m.smooth_ = smooth;
  m.base_ = {m.keys_[0].rotation.toRotationMatrix(), m.keys_[0].position};
  return m;
}

RigidPose ColliderMotion::pose(double t) const {
  switch (kind_) {
    case Kind::Static:
      return base_;
    case Kind::ConstantVelocity: {
      const double angle = t * w_.norm();
      const Mat3 dR = angle > 0 ? Eigen::AngleAxisd(angle, w_.normalized()).toRotationMatrix()
                                : Mat3::Identity();
      return {dR * base_.R, base_.t + t * v_};
    }
    case Kind::Keyframed: {
      if (t <= keys_.front().time) return {keys_.front().rotation.toRotationMatrix(), keys_.front().position};
      if (t >= keys_.back().time) return {keys_.back().rotation.toRotationMatrix(), keys_.back().position};
      const auto it = std::upper_bound(keys_.begin(), keys_.end(), t,
                                       [](double x, const Keyframe& k) { return x < k.time; });
      const Keyframe& b = *it;
      const Keyframe& a = *(it - 1);
      double s = (t - a.time) / (b.time - a.time);
      if (smooth_) s = s * s * (3.0 - 2.0 * s);
      return {a.rotation.slerp(s, b.rotation).toRotationMatrix(), (1 - s) * a.position + s * b.position};
    }
  }
  return base_;
}

}  // namespace impulse
