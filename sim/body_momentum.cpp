#include "sim/body_momentum.hpp"

namespace impulse {

MomentumTarget momentum_about_origin(const Eigen::VectorXd& masses, const Positions& x,
                                     const Positions& v, int begin, int end) {
  MomentumTarget t;
  for (int i = begin; i < end; ++i) {
    const Vec3 p = masses[i] * v.row(i).transpose();
    t.linear += p;
    t.angular += x.row(i).transpose().cross(p);
  }
  return t;
}

MomentumTarget step_momentum(const Eigen::VectorXd& masses, const Positions& x_start, const Positions& x_end,
                             double dt, int begin, int end) {
  MomentumTarget t;
  for (int i = begin; i < end; ++i) {
    const Vec3 p = masses[i] * ((x_end.row(i) - x_start.row(i)) / dt).transpose();
    t.linear += p;
    t.angular += x_end.row(i).transpose().cross(p);
  }
  return t;
}

}  // namespace impulse
