#include "contact/penalty_contact_system.hpp"

#include <limits>

#include <tbb/parallel_for.h>

#include "sim/model.hpp"

namespace impulse {
namespace {

class PenaltyTerm final : public StepTerm {
 public:
  PenaltyTerm(const ColliderList& c, const ContactParameters& p, const Eigen::VectorXd& m)
      : energy_(c, p, m) {}
  const Energy& energy() const override { return energy_; }
  void begin_step(const State&, double t_end) override { energy_.set_time(t_end); }
  PenaltyContactEnergy& penalty() { return energy_; }

 private:
  PenaltyContactEnergy energy_;
};

class FrictionTerm final : public StepTerm {
 public:
  FrictionTerm(const ColliderList& c, const ContactParameters& p, const Eigen::VectorXd& m, double dt)
      : energy_(c, p, m, dt) {}
  const Energy& energy() const override { return energy_; }
  void begin_step(const State& start, double t_end) override { energy_.lag(start.x, start.t, t_end); }
  FrictionEnergy& friction() { return energy_; }

 private:
  FrictionEnergy energy_;
};

/// The nearest of the colliders at time t to p (distance infinite without any).
DistanceSample nearest_collider(const ColliderList& colliders, const Vec3& p, double t) {
  DistanceSample nearest;
  nearest.distance = std::numeric_limits<double>::infinity();
  for (const auto& c : colliders) {
    DistanceSample s = c->sample(p, t);
    if (s.distance < nearest.distance) nearest = std::move(s);
  }
  return nearest;
}

bool has_friction(const ColliderList& colliders) {
  for (const auto& c : colliders)
    if (c->friction() > 0) return true;
  return false;
}

/// Per-vertex implicit contact solve of the momentum step (3x3 Newton with backtracking).
class PerVertexContact final : public MomentumStepContact {
 public:
  PerVertexContact(const Model& model, const ColliderList& c, const ContactParameters& p)
      : colliders_(c), params_(p), masses_(model.masses()), dt_(model.dt()), penalty_(c, p, model.masses()),
        friction_(c, p, model.masses(), model.dt()), with_friction_(has_friction(c)) {}

  void project(const State& start, double t_end, const std::vector<char>& pinned,
               Positions* x_tilde) override {
    penalty_.set_time(t_end);
    if (with_friction_) friction_.lag(start.x, start.t, t_end);
    solve_all(pinned, with_friction_, x_tilde);
  }

  void separate(const State&, double t_end, const std::vector<char>& pinned, Positions* x) override {
    penalty_.set_time(t_end);
    solve_all(pinned, false, x);
  }

  ContactGap nearest(const Vec3& position, double t_end) const override {
    const DistanceSample s = nearest_collider(colliders_, position, t_end);
    return {s.distance, colliders_.empty() ? Vec3::Zero() : Vec3(s.gradient.normalized())};
  }
  double thickness() const override { return params_.thickness; }
  double stiffness() const override { return params_.stiffness; }

 private:
  void solve_all(const std::vector<char>& pinned, bool friction, Positions* x) const {
    tbb::parallel_for(0, int(x->rows()), [&](int i) {
      if (pinned[i]) return;
      x->row(i) = solve_vertex(i, x->row(i).transpose(), friction).transpose();
    });
  }

  double phi(int i, const Vec3& x, const Vec3& target, bool friction) const {
    double e = 0.5 * masses_[i] / (dt_ * dt_) * (x - target).squaredNorm() + penalty_.local_value(i, x);
    if (friction) e += friction_.local_value(i, x);
    return e;
  }

  Vec3 solve_vertex(int i, const Vec3& target, bool friction) const {
    Vec3 x = target;
    const double inertia = masses_[i] / (dt_ * dt_);
    for (int it = 0; it < 20; ++it) {
      Vec3 g = inertia * (x - target) + penalty_.local_gradient(i, x);
      Mat3 H = inertia * Mat3::Identity() + penalty_.local_hessian(i, x, true);
      if (friction) {
        g += friction_.local_gradient(i, x);
        H += friction_.local_hessian(i, x, true);
      }
      if (g.norm() == 0.0) break;
      const Vec3 dx = -H.ldlt().solve(g);
      const double e0 = phi(i, x, target, friction);
      double alpha = 1.0;
      while (alpha > 1e-8 && !(phi(i, x + alpha * dx, target, friction) <= e0 + 1e-4 * alpha * g.dot(dx)))
        alpha *= 0.5;
      if (alpha <= 1e-8) break;
      x += alpha * dx;
      if (dx.lpNorm<Eigen::Infinity>() * alpha < 1e-12 * (1.0 + x.norm())) break;
    }
    return x;
  }

  ColliderList colliders_;
  ContactParameters params_;
  Eigen::VectorXd masses_;
  double dt_;
  PenaltyContactEnergy penalty_;
  FrictionEnergy friction_;
  bool with_friction_;
};

}  // namespace

std::vector<std::unique_ptr<StepTerm>> PenaltyContactSystem::make_step_terms(const Model& model) const {
  std::vector<std::unique_ptr<StepTerm>> terms;
  terms.push_back(std::make_unique<PenaltyTerm>(colliders_, params_, model.masses()));
  if (has_friction(colliders_))
    terms.push_back(std::make_unique<FrictionTerm>(colliders_, params_, model.masses(), model.dt()));
  return terms;
}

std::unique_ptr<MomentumStepContact> PenaltyContactSystem::make_momentum_step_contact(
    const Model& model) const {
  return std::make_unique<PerVertexContact>(model, colliders_, params_);
}

ContactStats PenaltyContactSystem::statistics(const Positions& x, double t) const {
  ContactStats s;
  int penetrating = 0;
  double sum = 0.0;
  for (int i = 0; i < x.rows(); ++i) {
    const double d = nearest_collider(colliders_, x.row(i).transpose(), t).distance;
    if (d < 0) {
      ++penetrating;
      sum += -d;
      s.max_penetration = std::max(s.max_penetration, -d);
    }
  }
  s.mean_penetration = penetrating ? sum / penetrating : 0.0;
  s.penetrating_fraction = x.rows() ? double(penetrating) / x.rows() : 0.0;
  return s;
}

}  // namespace impulse
