#include "contact/shapes.hpp"

#include <unsupported/Eigen/AutoDiff>

namespace impulse {
namespace {

template <typename S>
using V3 = Eigen::Matrix<S, 3, 1>;

template <typename S>
S abs_of(const S& x) { return x < S(0) ? S(-x) : x; }

template <typename S>
S length(const V3<S>& v) {
  using std::sqrt;
  return sqrt(v.squaredNorm());
}

/// CRTP base: the derived shape gives distance<S>(p) and gradient<S>(p).
template <typename Derived>
class AnalyticShape : public Shape {
 public:
  DistanceSample sample(const Vec3& p) const override {
    const Derived& self = static_cast<const Derived&>(*this);
    DistanceSample s;
    s.distance = self.template distance<double>(p);
    s.gradient = self.template gradient<double>(p);
    using Dual = Eigen::AutoDiffScalar<Eigen::Vector3d>;
    V3<Dual> q;
    for (int i = 0; i < 3; ++i) q[i] = Dual(p[i], 3, i);
    const V3<Dual> g = self.template gradient<Dual>(q);
    for (int i = 0; i < 3; ++i) {
      if (g[i].derivatives().size())
        s.hessian.row(i) = g[i].derivatives().transpose();
      else
        s.hessian.row(i).setZero();
    }
    s.hessian = 0.5 * (s.hessian + s.hessian.transpose());
    return s;
  }
};

class Plane final : public AnalyticShape<Plane> {
 public:
  std::string kind() const override { return "plane"; }
  template <typename S> S distance(const V3<S>& p) const { return p.y(); }
  template <typename S> V3<S> gradient(const V3<S>& p) const {
    return V3<S>(S(0) * p.x(), S(1), S(0) * p.z());
  }
};

class Sphere final : public AnalyticShape<Sphere> {
 public:
  explicit Sphere(double r) : r_(r) {}
  std::string kind() const override { return "sphere"; }
  template <typename S> S distance(const V3<S>& p) const { return length(p) - S(r_); }
  template <typename S> V3<S> gradient(const V3<S>& p) const {
    const S n = length(p);
    if (!(n > S(0))) return V3<S>(S(0), S(1), S(0));
    return p / n;
  }
 private:
  double r_;
};

class Box final : public AnalyticShape<Box> {
 public:
  explicit Box(const Vec3& b) : b_(b) {}
  std::string kind() const override { return "box"; }
  template <typename S> S distance(const V3<S>& p) const {
    V3<S> q, o;
    for (int i = 0; i < 3; ++i) {
      q[i] = abs_of(p[i]) - S(b_[i]);
      o[i] = q[i] > S(0) ? q[i] : S(0) * q[i];
    }
    S inside = q[0];
    for (int i = 1; i < 3; ++i) inside = q[i] > inside ? q[i] : inside;
    if (inside > S(0)) inside = S(0) * inside;
    return length(o) + inside;
  }
  template <typename S> V3<S> gradient(const V3<S>& p) const {
    V3<S> q, o, g;
    bool outside = false;
    for (int i = 0; i < 3; ++i) {
      q[i] = abs_of(p[i]) - S(b_[i]);
      o[i] = q[i] > S(0) ? q[i] : S(0) * q[i];
      outside = outside || q[i] > S(0);
    }
    if (outside) {
      const S n = length(o);
      for (int i = 0; i < 3; ++i) g[i] = (p[i] < S(0) ? S(-1) : S(1)) * o[i] / n;
      return g;
    }
    int k = 0;
    for (int i = 1; i < 3; ++i)
      if (q[i] > q[k]) k = i;
    for (int i = 0; i < 3; ++i) g[i] = S(0) * p[i];
    g[k] = p[k] < S(0) ? S(-1) : S(1);
    return g;
  }
 private:
  Vec3 b_;
};

class Capsule final : public AnalyticShape<Capsule> {
 public:
  Capsule(double h, double r) : h_(h), r_(r) {}
  std::string kind() const override { return "capsule"; }
  template <typename S> V3<S> offset(const V3<S>& p) const {
    S y = p.y();
    if (y > S(h_)) y = S(h_);
    if (y < S(-h_)) y = S(-h_);
    return V3<S>(p.x(), p.y() - y, p.z());
  }
  template <typename S> S distance(const V3<S>& p) const { return length(offset(p)) - S(r_); }
  template <typename S> V3<S> gradient(const V3<S>& p) const {
    const V3<S> v = offset(p);
    const S n = length(v);
    if (!(n > S(0))) return V3<S>(S(1), S(0), S(0));
    return v / n;
  }
 private:
  double h_, r_;
};

class Torus final : public AnalyticShape<Torus> {
 public:
  Torus(double R, double r) : R_(R), r_(r) {}
  std::string kind() const override { return "torus"; }
  template <typename S> S distance(const V3<S>& p) const {
    using std::sqrt;
    const S rho = sqrt(p.x() * p.x() + p.z() * p.z());
    const S a = rho - S(R_), b = p.y();
    return sqrt(a * a + b * b) - S(r_);
  }
  template <typename S> V3<S> gradient(const V3<S>& p) const {
    using std::sqrt;
    const S rho = sqrt(p.x() * p.x() + p.z() * p.z());
    const S a = rho - S(R_), b = p.y();
    const S n = sqrt(a * a + b * b);
    if (!(n > S(0))) return V3<S>(S(0), S(1), S(0));
    if (!(rho > S(0))) return V3<S>(S(0), b / n, S(0));
    return V3<S>(a / n * p.x() / rho, b / n, a / n * p.z() / rho);
  }
 private:
  double R_, r_;
};

}  // namespace

std::unique_ptr<Shape> make_plane() { return std::make_unique<Plane>(); }
std::unique_ptr<Shape> make_box(const Vec3& b) { return std::make_unique<Box>(b); }
std::unique_ptr<Shape> make_sphere(double r) { return std::make_unique<Sphere>(r); }
std::unique_ptr<Shape> make_capsule(double h, double r) { return std::make_unique<Capsule>(h, r); }
std::unique_ptr<Shape> make_torus(double R, double r) { return std::make_unique<Torus>(R, r); }

}  // namespace impulse
