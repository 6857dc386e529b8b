#include "datagen/dataset_generator.hpp"

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include "contact/penalty_contact_system.hpp"
#include "datagen/rest_mesh_jitter.hpp"
#include "mesh/mesh_generation.hpp"
#include "scene_format/initial_deformation.hpp"
#include "sim/implicit_euler_stepper.hpp"
#include "sim/model_builder.hpp"

namespace impulse {
namespace {

/// SplitMix64: decorrelates (seed, index) into a trajectory seed.
unsigned long long splitmix(unsigned long long x) {
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  return x ^ (x >> 31);
}

/// A portable random stream (the same numbers on every platform and library).
class Random {
 public:
  explicit Random(unsigned long long seed) : state_(seed) {}
  double uniform() { return double(splitmix(state_++) >> 11) * 0x1.0p-53; }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double uniform(const Interval& i) { return uniform(i.lo, i.hi); }
  double log_uniform(const Interval& i) {
    return i.lo == i.hi ? i.lo : std::exp(uniform(std::log(i.lo), std::log(i.hi)));
  }
  Vec3 direction() {
    const double z = uniform(-1, 1), a = uniform(0, 2 * M_PI), r = std::sqrt(1 - z * z);
    return Vec3(r * std::cos(a), r * std::sin(a), z);
  }

 private:
  unsigned long long state_;
};

Vec3 centre(const Positions& x) { return 0.5 * (x.colwise().minCoeff() + x.colwise().maxCoeff()).transpose(); }

/// x = c + A (X - c), A = I + U(-a, a)^{3x3} with det A >= 0.3.
void affine_deform(Random& r, double a, Positions* x, nlohmann::json* sample) {
  Mat3 A;
  do {
    for (int i = 0; i < 9; ++i) A(i / 3, i % 3) = (i % 4 == 0 ? 1.0 : 0.0) + r.uniform(-a, a);
  } while (A.determinant() < 0.3);
  const Vec3 c = centre(*x);
  for (int i = 0; i < x->rows(); ++i) x->row(i) = (c + A * (x->row(i).transpose() - c)).transpose();
  (*sample)["affine"] = {A(0, 0), A(0, 1), A(0, 2), A(1, 0), A(1, 1), A(1, 2), A(2, 0), A(2, 1), A(2, 2)};
}

/// The box's longest axis (0, 1, 2 = x, y, z) and its extent along it (m).
std::pair<int, double> longest_axis(const Positions& x) {
  const Vec3 extent = (x.colwise().maxCoeff() - x.colwise().minCoeff()).transpose();
  int axis = 0;
  extent.maxCoeff(&axis);
  return {axis, extent(axis)};
}

/// Twists a box about its longest axis by U(-a, a) rad over its length, as a
/// scene's "twist" (the Armadillo's start: 1.5 rad over its 1 m height); no
/// random draw when a = 0.
void random_twist(Random& r, double a, Positions* x, nlohmann::json* sample) {
  if (a <= 0) return;
  const auto [axis, length] = longest_axis(*x);
  DeformationSpec d;
  d.kind = "twist";
  d.axis = Vec3::Unit(axis);
  d.rate = r.uniform(-a, a) / length;
  apply_deformation(d, centre(*x), x);
  (*sample)["twist"] = {{"axis", axis}, {"rate", d.rate}};
}

/// Bends a box along its longest axis towards one of the other two (uniform)
/// by U(-a, a) rad over its length, as a scene's "bend", at most so much that
/// the bent box keeps its inner side; no random draw when a = 0.
void random_bend(Random& r, double a, Positions* x, nlohmann::json* sample) {
  if (a <= 0) return;
  const auto [along, length] = longest_axis(*x);
  const int towards = (along + 1 + std::min(int(r.uniform() * 2), 1)) % 3;
  const Vec3 c = centre(*x);
  const double reach = (x->col(towards).array() - c(towards)).abs().maxCoeff();
  DeformationSpec d;
  d.kind = "bend";
  d.direction = Vec3::Unit(along);
  d.normal = Vec3::Unit(towards);
  // |k| h < 1/2 keeps every point on the inner side of the bending axis
  // (r = 1/k - h > 0) and the inner side compressed at most to half.
  d.curvature = std::clamp(r.uniform(-a, a) / length, -0.5 / reach, 0.5 / reach);
  apply_deformation(d, c, x);
  (*sample)["bend"] = {{"direction", along}, {"normal", towards}, {"curvature", d.curvature}};
}

/// Bends a sheet (in the x-z plane) along a random cubic Bezier profile: the
/// height is amplitude * size * B(t), t the position along a random in-plane
/// direction, B with four random control heights in [-1, 1].
void bezier_bend(Random& r, double amplitude, Positions* x, nlohmann::json* sample) {
  const double a = r.uniform(0, 2 * M_PI);
  const Vec3 d(std::cos(a), 0, std::sin(a));
  double b[4];
  for (double& k : b) k = r.uniform(-1, 1);
  const Vec3 c = centre(*x);
  double lo = 1e300, hi = -1e300;
  for (int i = 0; i < x->rows(); ++i) {
    const double s = (x->row(i).transpose() - c).dot(d);
    lo = std::min(lo, s);
    hi = std::max(hi, s);
  }
  const double size = hi - lo;
  for (int i = 0; i < x->rows(); ++i) {
    const double t = ((x->row(i).transpose() - c).dot(d) - lo) / size, u = 1 - t;
    const double B = u * u * u * b[0] + 3 * u * u * t * b[1] + 3 * u * t * t * b[2] + t * t * t * b[3];
    (*x)(i, 1) += amplitude * size * B;
  }
  (*sample)["bezier"] = {{"direction", {d.x(), d.z()}}, {"controls", {b[0], b[1], b[2], b[3]}}};
}

/// `count` ~ U{pin_count} distinct vertices, uniformly at random, sorted.
std::vector<int> random_vertex_pins(Random& r, const Interval& pin_count, Eigen::Index vertices) {
  const int n = int(std::lround(r.uniform(pin_count.lo - 0.5 + 1e-9, pin_count.hi + 0.5 - 1e-9)));
  std::vector<int> pins;
  while (int(pins.size()) < std::min<int>(n, int(vertices))) {
    const int v = std::min(int(r.uniform() * vertices), int(vertices) - 1);
    if (std::find(pins.begin(), pins.end(), v) == pins.end()) pins.push_back(v);
  }
  std::sort(pins.begin(), pins.end());
  return pins;
}

/// A hanging sheet's pins: every vertex on one of the four sides of the sheet
/// (in the x-z plane, chosen uniformly) within the centred part of that side
/// whose length is U(fraction) of the side's, as a line of pins holds a
/// curtain (the paper scenes cloth_swing and cloth_release).
std::vector<int> edge_pins(Random& r, const Interval& fraction, const Positions& rest, nlohmann::json* sample) {
  const int side = std::min(int(r.uniform() * 4), 3);      // -x, +x, -z, +z
  const int across = side < 2 ? 0 : 2, along = 2 - across;  // the side is a line of constant `across`
  const double f = r.uniform(fraction);
  const double extreme = side % 2 == 0 ? rest.col(across).minCoeff() : rest.col(across).maxCoeff();
  const double lo = rest.col(along).minCoeff(), hi = rest.col(along).maxCoeff();
  const double mid = 0.5 * (lo + hi), half = 0.5 * f * (hi - lo), tol = 1e-6 * (hi - lo);
  std::vector<int> on_side, pins;
  for (int i = 0; i < rest.rows(); ++i)
    if (std::abs(rest(i, across) - extreme) <= tol) on_side.push_back(i);
  const auto off_middle = [&](int i) { return std::abs(rest(i, along) - mid); };
  for (int i : on_side)
    if (off_middle(i) <= half + tol) pins.push_back(i);
  if (pins.empty())  // a segment shorter than one edge: the side's vertex nearest its middle
    pins.push_back(*std::min_element(on_side.begin(), on_side.end(),
                                     [&](int a, int b) { return off_middle(a) < off_middle(b); }));
  (*sample)["pinned_edge"] = {{"side", side}, {"fraction", f}};
  return pins;
}

/// Moves the body (rest and start positions alike) so its lowest start vertex
/// sits `gap` above the ground plane y = 0, and samples the ground's friction.
DatasetGround place_above_ground(Random& r, const GroundConfig& g, Positions* rest, Positions* x,
                                 nlohmann::json* sample) {
  const double gap = r.uniform(g.drop_height);
  const double shift = gap - x->col(1).minCoeff();
  rest->col(1).array() += shift;
  x->col(1).array() += shift;
  const DatasetGround ground{r.uniform(g.friction), g.stiffness, g.thickness};
  (*sample)["ground"] = {{"drop_height", gap}, {"friction", ground.friction}};
  return ground;
}

std::shared_ptr<const ContactSystem> ground_contact(const DatasetGround& g) {
  auto plane = std::make_shared<const Collider>("ground", std::shared_ptr<const Shape>(make_plane()),
                                                ColliderMotion::fixed(RigidPose{}), g.friction);
  ContactParameters p;
  p.stiffness = g.stiffness;
  p.thickness = g.thickness;
  return std::make_shared<const PenaltyContactSystem>(ColliderList{plane}, p);
}

}  // namespace

Model model_of(const DatasetTrajectory& t) {
  ModelBuilder b;
  if (t.shell)
    b.add_shell("cloth", t.rest, t.triangles, {t.youngs_modulus, t.poisson_ratio, t.thickness, t.density, 1.0});
  else
    b.add_solid("cuboid", t.rest, t.tets, {t.youngs_modulus, t.poisson_ratio, t.density});
  if (!t.pins.empty()) b.add_pins(0, t.pins);
  if (t.ground) b.set_contact(ground_contact(*t.ground));
  b.set_gravity(t.gravity);
  b.set_time_step(t.dt);
  return b.build();
}

DatasetTrajectory generate_trajectory(const DatasetConfig& c, int index,
                                      const std::function<void(int, int)>& on_step) {
  DatasetTrajectory t;
  t.index = index;
  t.seed = splitmix(splitmix(c.seed) ^ static_cast<unsigned long long>(index));
  Random r(t.seed);
  t.shell = c.kind != "solid";
  t.dt = c.dt;
  PrimitiveSpec p;
  p.kind = t.shell ? "sheet" : "box";
  p.size = Vec3(r.uniform(c.size_x), t.shell ? 0.0 : r.uniform(c.size_y), r.uniform(c.size_z));
  p.resolution = r.uniform(c.resolution);
  p.resolution = std::min(p.resolution, 0.5 * std::min(p.size.x(), p.size.z()));
  if (t.shell && r.uniform() < c.hole_probability) {
    p.holes.count = 5;
    p.holes.radius = 0.08 * std::min(p.size.x(), p.size.z());
  }
  t.youngs_modulus = r.log_uniform(c.youngs_modulus);
  t.poisson_ratio = r.uniform(c.poisson_ratio);
  t.density = r.uniform(c.density);
  t.thickness = t.shell ? r.uniform(c.thickness) : 0.0;
  t.sample = {{"size", {p.size.x(), p.size.y(), p.size.z()}}, {"resolution", p.resolution},
              {"holes", p.holes.count}, {"youngs_modulus", t.youngs_modulus},
              {"poisson_ratio", t.poisson_ratio}, {"density", t.density}, {"thickness", t.thickness}};
  if (t.shell) {
    const TriMesh m = generate_surface_primitive(p);
    t.rest = m.vertices;
    t.triangles = m.triangles;
  } else {
    const TetMesh m = generate_tet_primitive(p);
    t.rest = m.vertices;
    t.tets = m.tets;
    if (c.rest_jitter > 0)
      t.sample["rest_jitter_moved"] = jitter_rest_mesh(c.rest_jitter, c.rest_jitter_min_quality, t.tets,
                                                       [&r] { return r.uniform(); }, &t.rest);
  }

  Positions x0 = t.rest;
  Vec3 v_lin = Vec3::Zero(), w = Vec3::Zero();
  if (c.kind == "pinned_cloth") {
    t.pins = c.pin_placement == "edge" ? edge_pins(r, c.pin_edge_fraction, t.rest, &t.sample)
                                       : random_vertex_pins(r, c.pin_count, t.rest.rows());
    t.gravity = r.direction() * r.uniform(c.force_magnitude);
  } else {
    if (t.shell) bezier_bend(r, c.bend_amplitude, &x0, &t.sample);
    else {
      random_twist(r, c.twist_angle, &x0, &t.sample);
      random_bend(r, c.bend_angle, &x0, &t.sample);
      affine_deform(r, c.affine_amplitude, &x0, &t.sample);
    }
    v_lin = r.direction() * r.uniform(0, c.max_speed);
    w = r.direction() * r.uniform(0, c.max_spin);
    t.gravity = c.gravity;
    if (c.ground.enabled) t.ground = place_above_ground(r, c.ground, &t.rest, &x0, &t.sample);
  }
  t.sample["pins"] = t.pins;
  t.sample["gravity"] = {t.gravity.x(), t.gravity.y(), t.gravity.z()};
  t.sample["velocity"] = {v_lin.x(), v_lin.y(), v_lin.z()};
  t.sample["spin"] = {w.x(), w.y(), w.z()};

  const Model model = model_of(t);
  t.masses = model.masses();
  State s = model.rest_state(), next;
  s.x = x0;
  const Vec3 com = (model.masses().asDiagonal() * x0).colwise().sum().transpose() / model.total_mass();
  for (int i = 0; i < s.x.rows(); ++i) s.v.row(i) = (v_lin + w.cross(s.x.row(i).transpose() - com)).transpose();
  for (int v : t.pins) s.v.row(v).setZero();
  NewtonOptions o;
  o.tolerance = c.ie_tolerance;
  ImplicitEulerStepper ie(o);
  auto record = [&](const State& st) {
    t.times.push_back(st.t);
    t.x.push_back(st.x);
    t.v.push_back(st.v);
  };
  record(s);
  for (int n = 1; n <= c.steps; ++n) {
    ie.step(model, s, &next);
    std::swap(s, next);
    if (n % c.record_every == 0) record(s);
    if (on_step) on_step(n, c.steps);
  }
  return t;
}

}  // namespace impulse
