#include "scene_format/initial_deformation.hpp"

#include <cmath>

#include <Eigen/Geometry>

namespace impulse {

void apply_deformation(const DeformationSpec& d, const Vec3& c, Positions* x) {
  for (int i = 0; i < x->rows(); ++i) {
    const Vec3 p = x->row(i).transpose() - c;
    Vec3 q = p;
    if (d.kind == "affine") {
      q = d.affine * p;
    } else if (d.kind == "twist") {
      q = Eigen::AngleAxisd(d.rate * p.dot(d.axis), d.axis) * p;
    } else if (d.kind == "bend" && d.curvature != 0.0) {
      // Arc-length s along `direction` maps onto a circle of radius 1/k that is
      // tangent to `direction` at the centre and curves towards `normal`.
      const double s = p.dot(d.direction), h = p.dot(d.normal), k = d.curvature;
      const Vec3 rest = p - s * d.direction - h * d.normal;
      const double r = 1.0 / k - h;  // distance to the bending axis
      q = rest + std::sin(k * s) * r * d.direction + (1.0 / k - std::cos(k * s) * r) * d.normal;
    } else if (d.kind == "fold") {
      const double beyond = p.dot(d.normal) - d.offset;
      if (beyond > 0) q = p - 2.0 * beyond * d.normal;
    }
    x->row(i) = (c + q).transpose();
  }
}

}  // namespace impulse
