#pragma once
// The immutable simulation model (MuJoCo habit): rest mesh(es), element lists,
// lumped masses, materials, pins and their motion, gravity, dt, and the internal
// energies. Built once by ModelBuilder; never mutated by a stepper.
#include <limits>
#include <string>
#include <vector>

#include "sim/contact_system.hpp"
#include "sim/energy.hpp"
#include "sim/instance_id.hpp"
#include "sim/materials/material_parameters.hpp"
#include "sim/state.hpp"

namespace impulse {

enum class BodyKind { Solid, Shell };

/// One deformable body; its vertices are the global range
/// [first_vertex, first_vertex + vertex_count).
struct Body {
  std::string name;
  BodyKind kind = BodyKind::Solid;
  int first_vertex = 0;
  int vertex_count = 0;
  SolidMaterial solid;  ///< used when kind == Solid
  ShellMaterial shell;  ///< used when kind == Shell
  TetList tets;         ///< global vertex indices (solids)
  TriList triangles;    ///< global vertex indices (shells)
};

/// Prescribed rigid motion of a pin group: each pinned vertex follows
///   p(t) = pivot + t v + R(t w) (p(0) - pivot),
/// R(t w) the rotation by angle t|w| about w. Pins act while t <= release_time.
struct PinMotion {
  Vec3 linear_velocity = Vec3::Zero();   ///< v (m/s)
  Vec3 angular_velocity = Vec3::Zero();  ///< w (rad/s)
  Vec3 pivot = Vec3::Zero();             ///< centre of rotation at t = 0 (m)
  double release_time = std::numeric_limits<double>::infinity();  ///< (s)
};

struct PinGroup {
  int body = 0;
  std::vector<int> vertices;  ///< global vertex indices
  Positions anchors;          ///< their positions at t = 0
  PinMotion motion;
};

class Model {
 public:
  int vertex_count() const { return static_cast<int>(rest_.rows()); }
  const Positions& rest_positions() const { return rest_; }
  /// #V lumped masses (kg).
  const Eigen::VectorXd& masses() const { return masses_; }
  double total_mass() const { return masses_.sum(); }
  const std::vector<Body>& bodies() const { return bodies_; }
  /// Body index of every vertex (#V).
  const std::vector<int>& body_of_vertex() const { return body_of_vertex_; }
  const std::vector<PinGroup>& pin_groups() const { return pins_; }
  /// Unique to this object and its contents (sim/instance_id.hpp): the key of
  /// the steppers' per-model caches.
  std::uint64_t id() const { return id_.value(); }
  /// Elastic energies (Neo-Hookean, membrane, bending), global indices.
  const std::vector<EnergyPtr>& internal_energies() const { return energies_; }
  const Vec3& gravity() const { return gravity_; }
  double dt() const { return dt_; }
  /// Bounding-box diagonal of the rest configuration (m): the scene size used
  /// by tolerances and metrics.
  double characteristic_length() const { return length_; }
  /// Contact with colliders; null when the scene has none.
  const ContactSystem* contact() const { return contact_.get(); }

  /// Vertices held by a pin during the step that ends at time t_end (1 = pinned).
  std::vector<char> pinned_mask(double t_end) const;
  /// True when a pin holds a vertex of body b during the step ending at t_end.
  bool body_is_pinned(int b, double t_end) const;
  /// Writes the prescribed position at time t of every vertex pinned at t.
  void apply_pin_targets(double t, Positions* x) const;

  /// Rest positions, zero velocities, t = 0.
  State rest_state() const;
  /// Sum of the internal energies at x (J).
  double elastic_energy(const Positions& x) const;

 private:
  friend class ModelBuilder;
  Positions rest_;
  Eigen::VectorXd masses_;
  std::vector<Body> bodies_;
  std::vector<int> body_of_vertex_;
  std::vector<PinGroup> pins_;
  std::vector<EnergyPtr> energies_;
  Vec3 gravity_ = Vec3::Zero();
  double dt_ = 1.0 / 60.0;
  double length_ = 1.0;
  std::shared_ptr<const ContactSystem> contact_;
  InstanceId id_;
};

}  // namespace impulse
