#include "sim/model_builder.hpp"

#include <cmath>
#include <set>
#include <sstream>

#include "sim/materials/discrete_shell_bending.hpp"
#include "sim/materials/neo_hookean.hpp"
#include "sim/materials/stvk_membrane.hpp"

namespace impulse {
namespace {

[[noreturn]] void fail(const std::string& message) { throw ModelError(message); }

std::string body_label(const Body& b) { return "body '" + b.name + "'"; }

void check_finite_positive(double value, const std::string& what) {
  if (!std::isfinite(value) || !(value > 0.0)) {
    std::ostringstream os;
    os << what << " must be positive and finite (got " << value << ")";
    fail(os.str());
  }
}

void check_poisson(double nu, const std::string& what) {
  if (!std::isfinite(nu) || !(nu > -1.0 && nu < 0.5)) {
    std::ostringstream os;
    os << what << " must lie in (-1, 0.5) (got " << nu << ")";
    fail(os.str());
  }
}

void check_vertices(const Body& b, const Positions& vertices) {
  if (vertices.rows() == 0) fail(body_label(b) + " has no vertices");
  for (int i = 0; i < vertices.rows(); ++i)
    if (!vertices.row(i).allFinite())
      fail(body_label(b) + " vertex " + std::to_string(i) + " has a non-finite coordinate");
}

template <typename Elements>
void check_indices(const Body& b, const Elements& elements, int vertex_count, const char* kind) {
  if (elements.rows() == 0) fail(body_label(b) + " has no " + kind + "s");
  for (int e = 0; e < elements.rows(); ++e) {
    std::set<int> distinct;
    for (int k = 0; k < elements.cols(); ++k) {
      const int v = elements(e, k);
      if (v < 0 || v >= vertex_count)
        fail(body_label(b) + " " + kind + " " + std::to_string(e) + " refers to vertex " +
             std::to_string(v) + ", outside [0, " + std::to_string(vertex_count) + ")");
      distinct.insert(v);
    }
    if (static_cast<int>(distinct.size()) != elements.cols())
      fail(body_label(b) + " " + kind + " " + std::to_string(e) + " repeats a vertex");
  }
}

void check_tet_volumes(const Body& b, const Positions& x, const TetList& tets) {
  for (int t = 0; t < tets.rows(); ++t) {
    Mat3 Dm;
    for (int k = 0; k < 3; ++k) Dm.col(k) = (x.row(tets(t, k + 1)) - x.row(tets(t, 0))).transpose();
    const double volume = Dm.determinant() / 6.0;
    if (!(volume > 0.0)) {
      std::ostringstream os;
      os << body_label(b) << " tet " << t << " has non-positive rest volume (" << volume
         << " m^3); tets must be positively oriented";
      fail(os.str());
    }
  }
}

void check_triangle_areas(const Body& b, const Positions& x, const TriList& tris) {
  for (int t = 0; t < tris.rows(); ++t) {
    const Vec3 e1 = x.row(tris(t, 1)) - x.row(tris(t, 0));
    const Vec3 e2 = x.row(tris(t, 2)) - x.row(tris(t, 0));
    if (!(e1.cross(e2).norm() > 0.0))
      fail(body_label(b) + " triangle " + std::to_string(t) + " has zero rest area");
  }
}

}  // namespace

int ModelBuilder::add_solid(const std::string& name, const Positions& vertices,
                            const TetList& tets, const SolidMaterial& material) {
  BodyInput in;
  in.body.name = name;
  in.body.kind = BodyKind::Solid;
  in.body.solid = material;
  in.vertices = vertices;
  in.tets = tets;
  bodies_.push_back(std::move(in));
  return static_cast<int>(bodies_.size()) - 1;
}

int ModelBuilder::add_shell(const std::string& name, const Positions& vertices,
                            const TriList& triangles, const ShellMaterial& material) {
  BodyInput in;
  in.body.name = name;
  in.body.kind = BodyKind::Shell;
  in.body.shell = material;
  in.vertices = vertices;
  in.triangles = triangles;
  bodies_.push_back(std::move(in));
  return static_cast<int>(bodies_.size()) - 1;
}

void ModelBuilder::add_pins(int body, const std::vector<int>& local_vertices,
                            const PinMotion& motion, const Positions* anchors) {
  PinInput in{body, local_vertices, motion, std::nullopt};
  if (anchors) in.anchors = *anchors;
  pins_.push_back(std::move(in));
}

void ModelBuilder::set_gravity(const Vec3& g) { gravity_ = g; }
void ModelBuilder::set_time_step(double dt) { dt_ = dt; }

Model ModelBuilder::build() const {
  check_finite_positive(dt_, "time step dt");
  if (!gravity_.allFinite()) fail("gravity must be finite");
  if (bodies_.empty()) fail("the model has no bodies");

  Model m;
  m.gravity_ = gravity_;
  m.dt_ = dt_;
  m.contact_ = contact_;
  int total = 0;
  for (const BodyInput& in : bodies_) total += static_cast<int>(in.vertices.rows());
  m.rest_.resize(total, 3);
  m.masses_ = Eigen::VectorXd::Zero(total);
  m.body_of_vertex_.resize(total);

  int offset = 0;
  for (size_t bi = 0; bi < bodies_.size(); ++bi) {
    const BodyInput& in = bodies_[bi];
    Body body = in.body;
    const std::string label = body_label(body);
    const int nv = static_cast<int>(in.vertices.rows());
    check_vertices(body, in.vertices);
    body.first_vertex = offset;
    body.vertex_count = nv;
    m.rest_.middleRows(offset, nv) = in.vertices;
    for (int i = 0; i < nv; ++i) m.body_of_vertex_[offset + i] = static_cast<int>(bi);

    if (body.kind == BodyKind::Solid) {
      const SolidMaterial& mat = body.solid;
      check_finite_positive(mat.youngs_modulus, label + " youngs_modulus");
      check_poisson(mat.poisson_ratio, label + " poisson_ratio");
      check_finite_positive(mat.density, label + " density");
      check_indices(body, in.tets, nv, "tet");
      check_tet_volumes(body, in.vertices, in.tets);
      body.tets = in.tets.array() + offset;
      auto energy = std::make_shared<NeoHookeanEnergy>(m.rest_, body.tets, mat);
      for (int t = 0; t < body.tets.rows(); ++t)
        for (int k = 0; k < 4; ++k)
          m.masses_[body.tets(t, k)] += 0.25 * mat.density * energy->rest_volume(t);
      m.energies_.push_back(energy);
    } else {
      const ShellMaterial& mat = body.shell;
      check_finite_positive(mat.youngs_modulus, label + " youngs_modulus");
      check_poisson(mat.poisson_ratio, label + " poisson_ratio");
      check_finite_positive(mat.thickness, label + " thickness");
      check_finite_positive(mat.density, label + " density");
      if (!std::isfinite(mat.bending_scale) || mat.bending_scale < 0.0)
        fail(label + " bending_scale must be finite and non-negative");
      check_indices(body, in.triangles, nv, "triangle");
      check_triangle_areas(body, in.vertices, in.triangles);
      body.triangles = in.triangles.array() + offset;
      auto membrane = std::make_shared<StvkMembraneEnergy>(m.rest_, body.triangles, mat);
      for (int t = 0; t < body.triangles.rows(); ++t)
        for (int k = 0; k < 3; ++k)
          m.masses_[body.triangles(t, k)] +=
              mat.density * mat.thickness * membrane->rest_area(t) / 3.0;
      m.energies_.push_back(membrane);
      if (mat.bending_scale > 0.0) {
        try {
          m.energies_.push_back(
              std::make_shared<DiscreteShellBendingEnergy>(m.rest_, body.triangles, mat));
        } catch (const std::invalid_argument& e) {
          fail(label + ": " + e.what());
        }
      }
    }
    for (int i = 0; i < nv; ++i)
      if (!(m.masses_[offset + i] > 0.0))
        fail(label + " vertex " + std::to_string(i) + " belongs to no element (zero mass)");
    m.bodies_.push_back(std::move(body));
    offset += nv;
  }

  for (size_t p = 0; p < pins_.size(); ++p) {
    const PinInput& in = pins_[p];
    const std::string label = "pin group " + std::to_string(p);
    if (in.body < 0 || in.body >= static_cast<int>(m.bodies_.size()))
      fail(label + " refers to body " + std::to_string(in.body) + ", which does not exist");
    const Body& body = m.bodies_[in.body];
    if (!in.motion.linear_velocity.allFinite() || !in.motion.angular_velocity.allFinite() ||
        !in.motion.pivot.allFinite())
      fail(label + " has a non-finite motion");
    if (std::isnan(in.motion.release_time) || in.motion.release_time < 0.0)
      fail(label + " release_time must be non-negative");
    if (in.anchors && (in.anchors->rows() != static_cast<int>(in.vertices.size()) ||
                       !in.anchors->allFinite()))
      fail(label + " anchors must be finite, one row per pinned vertex");
    PinGroup g;
    g.body = in.body;
    g.motion = in.motion;
    g.anchors.resize(in.vertices.size(), 3);
    for (size_t k = 0; k < in.vertices.size(); ++k) {
      const int v = in.vertices[k];
      if (v < 0 || v >= body.vertex_count)
        fail(label + " vertex " + std::to_string(v) + " is outside " + body_label(body) +
             " [0, " + std::to_string(body.vertex_count) + ")");
      g.vertices.push_back(body.first_vertex + v);
      if (in.anchors)
        g.anchors.row(k) = in.anchors->row(k);
      else
        g.anchors.row(k) = m.rest_.row(body.first_vertex + v);
    }
    m.pins_.push_back(std::move(g));
  }

  const Vec3 lo = m.rest_.colwise().minCoeff(), hi = m.rest_.colwise().maxCoeff();
  m.length_ = (hi - lo).norm();
  if (!(m.length_ > 0.0)) fail("the model has zero extent");
  return m;
}

}  // namespace impulse
