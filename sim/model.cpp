#include "sim/model.hpp"

#include <Eigen/Geometry>

namespace impulse {
namespace {

bool pin_active(const PinMotion& m, double t) { return t <= m.release_time * (1.0 + 1e-12); }

}  // namespace

std::vector<char> Model::pinned_mask(double t_end) const {
  std::vector<char> mask(vertex_count(), 0);
  for (const PinGroup& g : pins_)
    if (pin_active(g.motion, t_end))
      for (int v : g.vertices) mask[v] = 1;
  return mask;
}

bool Model::body_is_pinned(int b, double t_end) const {
  for (const PinGroup& g : pins_)
    if (g.body == b && !g.vertices.empty() && pin_active(g.motion, t_end)) return true;
  return false;
}

void Model::apply_pin_targets(double t, Positions* x) const {
  for (const PinGroup& g : pins_) {
    if (!pin_active(g.motion, t)) continue;
    const PinMotion& m = g.motion;
    const double angle = t * m.angular_velocity.norm();
    const Mat3 R = angle > 0.0
                       ? Eigen::AngleAxisd(angle, m.angular_velocity.normalized()).toRotationMatrix()
                       : Mat3::Identity();
    for (size_t k = 0; k < g.vertices.size(); ++k) {
      const Vec3 p0 = g.anchors.row(k).transpose();
      x->row(g.vertices[k]) = (m.pivot + t * m.linear_velocity + R * (p0 - m.pivot)).transpose();
    }
  }
}

State Model::rest_state() const {
  State s;
  s.t = 0.0;
  s.x = rest_;
  s.v = Positions::Zero(vertex_count(), 3);
  return s;
}

double Model::elastic_energy(const Positions& x) const {
  double e = 0.0;
  for (const EnergyPtr& E : energies_) e += E->value(x);
  return e;
}

}  // namespace impulse
