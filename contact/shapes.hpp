#pragma once
// Collider shapes: signed distance d (negative inside), its gradient and its
// Hessian, in the shape's local frame.
//
// Analytic shapes [Quilez, "distance functions"]: half-space (plane y = 0,
// outside is +y), box (half extents b), sphere (radius r), capsule (segment
// from (0,-h,0) to (0,h,0), radius r), torus about the y axis (radii R, r).
// Each gives its distance and closed-form gradient; the Hessian is the
// forward-mode derivative of the gradient (exact to rounding).
#include <memory>
#include <string>

#include "sim/types.hpp"

namespace impulse {

struct DistanceSample {
  double distance = 0.0;
  Vec3 gradient = Vec3::Zero();
  Mat3 hessian = Mat3::Zero();
};

class Shape {
 public:
  virtual ~Shape() = default;
  virtual std::string kind() const = 0;
  /// Distance, gradient and Hessian at local point p.
  virtual DistanceSample sample(const Vec3& p) const = 0;
};

std::unique_ptr<Shape> make_plane();
std::unique_ptr<Shape> make_box(const Vec3& half_extents);
std::unique_ptr<Shape> make_sphere(double radius);
std::unique_ptr<Shape> make_capsule(double half_length, double radius);
std::unique_ptr<Shape> make_torus(double major_radius, double minor_radius);

}  // namespace impulse
