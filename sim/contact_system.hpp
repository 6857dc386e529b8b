#pragma once
// The interface through which steppers in sim/ and neural/ use contact without
// depending on its implementation (contact/ implements it; the scene builder
// attaches one to the Model when a scene has colliders).
//
// - The implicit-Euler stepper adds the contact and friction potentials to its
//   step potential through StepTerms, refreshed at the start of every step
//   (friction is lagged: normal forces and tangent frames from the step's start).
// - The neural steppers resolve contact in the momentum step: a per-vertex
//   implicit solve against the colliders (project_momentum_step).
#include <memory>
#include <vector>

#include "sim/energy.hpp"
#include "sim/state.hpp"

namespace impulse {

class Model;

/// A potential term that depends on the step (its start state and end time).
class StepTerm {
 public:
  virtual ~StepTerm() = default;
  virtual const Energy& energy() const = 0;
  /// Called before each step's solve with the start state and t_{n+1}.
  virtual void begin_step(const State& start, double t_end) = 0;
};

/// |net force of the terms at x| dt (N s): a step's contact and friction impulse.
double net_step_term_impulse(const std::vector<std::unique_ptr<StepTerm>>& terms, const Positions& x, double dt);

/// Penetration statistics of a configuration against the colliders.
struct ContactStats {
  double max_penetration = 0.0;   ///< max over vertices of max(0, -d) (m)
  double mean_penetration = 0.0;  ///< mean of -d over penetrating vertices (m)
  double penetrating_fraction = 0.0;
};

/// A point's distance to the nearest collider (m) and that distance's
/// gradient, the unit outward normal.
struct ContactGap {
  double distance = 0.0;
  Vec3 normal = Vec3::Zero();
};

/// Resolves contact in the momentum step: each free vertex i minimizes
///   m_i/(2 dt^2) |x - x_tilde_i|^2 + E_contact,i(x) + D_friction,i(x)
/// on its own (a few 3x3 Newton iterations), so the contact impulse, which
/// changes momentum legitimately, comes from the momentum step.
class MomentumStepContact {
 public:
  virtual ~MomentumStepContact() = default;
  /// x_tilde: the collision-free momentum step on entry, the result on exit.
  virtual void project(const State& start, double t_end, const std::vector<char>& pinned,
                       Positions* x_tilde) = 0;
  /// The same per-vertex solve with the penalty only, on positions that
  /// something after the momentum step (a network) has moved: pushes vertices
  /// it moved into a collider's contact layer back out. Friction is not applied
  /// again; it acted once, in project().
  virtual void separate(const State& start, double t_end, const std::vector<char>& pinned,
                        Positions* x) = 0;
  /// The nearest collider at t_end to `position`: its distance and normal
  /// (distance infinite without colliders).
  virtual ContactGap nearest(const Vec3& position, double t_end) const = 0;
  /// The penalty m kappa/2 (d_hat - d)^2: d_hat (m) and kappa (1/s^2, per unit mass).
  virtual double thickness() const = 0;
  virtual double stiffness() const = 0;
};

class ContactSystem {
 public:
  virtual ~ContactSystem() = default;
  virtual int collider_count() const = 0;
  /// Penalty and friction terms for the implicit-Euler potential.
  virtual std::vector<std::unique_ptr<StepTerm>> make_step_terms(const Model& model) const = 0;
  /// Contact resolution for the momentum step of the neural steppers.
  virtual std::unique_ptr<class MomentumStepContact> make_momentum_step_contact(
      const Model& model) const = 0;
  virtual ContactStats statistics(const Positions& x, double t) const = 0;
};

}  // namespace impulse
