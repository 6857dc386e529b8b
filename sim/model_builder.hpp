#pragma once
// Builds a Model from arrays, validating everything: the C++ API that tests use
// and that the scene loader builds on. Every problem is reported as a
// ModelError whose message names the body, element, vertex or parameter.
#include <optional>
#include <stdexcept>

#include "sim/model.hpp"

namespace impulse {

class ModelError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

class ModelBuilder {
 public:
  /// Adds a tetrahedral Neo-Hookean solid. vertices: #V by 3 (m); tets: #T by 4
  /// local indices, positively oriented. Returns the body index.
  int add_solid(const std::string& name, const Positions& vertices, const TetList& tets,
                const SolidMaterial& material);
  /// Adds a triangle shell (StVK membrane + discrete-shells bending unless
  /// material.bending_scale == 0). triangles: #F by 3 local indices.
  int add_shell(const std::string& name, const Positions& vertices, const TriList& triangles,
                const ShellMaterial& material);
  /// Pins vertices of a body (local indices), optionally moving them. The pins
  /// hold the vertices at `anchors` (their positions at t = 0, one row per
  /// vertex; default: the rest positions).
  void add_pins(int body, const std::vector<int>& local_vertices, const PinMotion& motion = {},
                const Positions* anchors = nullptr);
  void set_gravity(const Vec3& g);
  /// Attaches contact (colliders); see sim/contact_system.hpp.
  void set_contact(std::shared_ptr<const ContactSystem> contact) { contact_ = std::move(contact); }
  void set_time_step(double dt);

  /// Validates and builds. Throws ModelError.
  Model build() const;

 private:
  struct BodyInput {
    Body body;
    Positions vertices;
    TetList tets;
    TriList triangles;
  };
  struct PinInput {
    int body;
    std::vector<int> vertices;
    PinMotion motion;
    std::optional<Positions> anchors;
  };
  std::vector<BodyInput> bodies_;
  std::vector<PinInput> pins_;
  Vec3 gravity_ = Vec3::Zero();
  double dt_ = 1.0 / 60.0;
  std::shared_ptr<const ContactSystem> contact_;
};

}  // namespace impulse
