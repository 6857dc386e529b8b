// Finite-difference checks of the penalty contact and friction gradient and
// Hessian for every collider type, including the OpenVDB mesh level set.
// Each check asserts the derivatives are nonzero.
#include <gtest/gtest.h>

#include "contact/contact_energies.hpp"
#include "contact/mesh_level_set.hpp"
#include "mesh/surface_mesh_io.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

struct ColliderCase {
  std::string name;
  std::shared_ptr<const Collider> collider;
  Vec3 surface_point;  ///< a point on the surface (world, at t = 0.2)
  Vec3 normal;
};

std::vector<ColliderCase> collider_cases() {
  RigidPose pose;
  pose.R = Eigen::AngleAxisd(0.3, Vec3(1, 2, 3).normalized()).toRotationMatrix();
  pose.t = Vec3(0.1, -0.2, 0.3);
  // A moving collider: its pose at t differs from `pose`.
  const ColliderMotion moving = ColliderMotion::constant_velocity(pose, Vec3(0.2, 0, 0), Vec3(0, 0.5, 0));
  const double t = 0.2;
  auto world = [&](const Vec3& local) { return moving.pose(t).to_world(local); };
  auto dir = [&](const Vec3& local) { return (moving.pose(t).R * local).normalized(); };
  std::vector<ColliderCase> cases;
  auto add = [&](const std::string& name, std::shared_ptr<const Shape> shape, const Vec3& p, const Vec3& n) {
    auto collider = std::make_shared<Collider>(name, shape, moving, 0.4);
    Vec3 q = world(p);  // project onto the zero level set (matters for the faceted mesh)
    for (int k = 0; k < 3; ++k) {
      const DistanceSample d = collider->sample(q, t);
      q -= d.distance * d.gradient.normalized();
    }
    cases.push_back({name, collider, q, dir(n)});
  };
  add("plane", make_plane(), Vec3(0.3, 0, -0.2), Vec3::UnitY());
  add("box", make_box(Vec3(0.3, 0.2, 0.25)), Vec3(0.3, 0.05, 0.1), Vec3::UnitX());
  add("box_edge", make_box(Vec3(0.3, 0.2, 0.25)), Vec3(0.3, 0.2, 0.1), Vec3(1, 1, 0));
  add("sphere", make_sphere(0.25), Vec3(0, 0.25, 0), Vec3::UnitY());
  add("capsule", make_capsule(0.3, 0.1), Vec3(0.1, 0.1, 0), Vec3::UnitX());
  add("capsule_cap", make_capsule(0.3, 0.1), Vec3(0, 0.4, 0), Vec3::UnitY());
  add("torus", make_torus(0.4, 0.1), Vec3(0.5, 0, 0), Vec3::UnitX());
  const TriMesh torus = read_surface_mesh(std::string(IMPULSE_ASSETS_DIR) + "/meshes/torus.obj");
  LevelSetOptions o;
  o.voxel_size = 0.01;
  add("openvdb_torus", make_mesh_level_set(torus.vertices, torus.triangles, o), Vec3(0.4, 0, 0.1),
      Vec3::UnitZ());
  return cases;
}

/// Central-difference check of one per-vertex energy at x.
void check_vertex_energy(const StencilEnergy<1>& E, const Vec3& x, double h, double tol) {
  const Vec3 g = E.local_gradient(0, x);
  ASSERT_GT(g.norm(), 0.0) << "gradient is zero: the check would be vacuous";
  Vec3 fd;
  for (int k = 0; k < 3; ++k) {
    Vec3 xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    const double ep = E.local_value(0, xp), em = E.local_value(0, xm);
    ASSERT_NE(ep, em);
    fd[k] = (ep - em) / (2 * h);
  }
  EXPECT_LT((fd - g).norm(), tol * g.norm()) << "gradient " << g.transpose() << " fd " << fd.transpose();
  const Mat3 H = E.local_hessian(0, x, false);
  ASSERT_GT(H.norm(), 0.0);
  Mat3 fdH;
  for (int k = 0; k < 3; ++k) {
    Vec3 xp = x, xm = x;
    xp[k] += h;
    xm[k] -= h;
    fdH.col(k) = (E.local_gradient(0, xp) - E.local_gradient(0, xm)) / (2 * h);
  }
  EXPECT_LT((fdH - H).norm(), tol * H.norm()) << "H\n" << H << "\nfd\n" << fdH;
}

TEST(ContactDerivatives, PenaltyAndFrictionMatchFiniteDifferences) {
  const double t = 0.2, dt = 0.01;
  ContactParameters params;
  params.thickness = 0.01;
  const Eigen::VectorXd mass = Eigen::VectorXd::Constant(1, 0.3);
  for (const ColliderCase& c : collider_cases()) {
    SCOPED_TRACE(c.name);
    // Penalty at a few depths inside the contact layer (and below the surface).
    PenaltyContactEnergy penalty({c.collider}, params, mass);
    penalty.set_time(t);
    const Vec3 tangent = c.normal.unitOrthogonal();
    for (double depth : {0.007, 0.003, -0.002}) {
      const Vec3 x = c.surface_point + depth * c.normal + 0.002 * tangent;
      ASSERT_LT(c.collider->sample(x, t).distance, params.thickness);
      const double h = c.name == "openvdb_torus" ? 1e-5 : 1e-6;  // stay inside one voxel cell
      check_vertex_energy(penalty, x, h, c.name == "openvdb_torus" ? 1e-3 : 1e-5);
    }
    // Friction lagged at a start point in contact, evaluated at sliding (y >
    // eps) and sticking (y < eps) tangential displacements.
    FrictionEnergy friction({c.collider}, params, mass, dt);
    Positions start(1, 3);
    start.row(0) = (c.surface_point + 0.004 * c.normal).transpose();
    friction.lag(start, t - dt, t);
    const Vec3 anchor = c.collider->motion().carry(start.row(0).transpose(), t - dt, t);
    const double eps = params.friction_velocity * dt;
    for (double slide : {5.0 * eps, 0.4 * eps}) {
      const Vec3 x = anchor + slide * tangent + 0.3 * slide * c.normal;
      check_vertex_energy(friction, x, 1e-3 * eps, 1e-4);
    }
  }
}

TEST(ContactDerivatives, FrictionForceIsBoundedByCoulomb) {
  const ColliderCase c = collider_cases()[0];
  ContactParameters params;
  const Eigen::VectorXd mass = Eigen::VectorXd::Constant(1, 2.0);
  FrictionEnergy friction({c.collider}, params, mass, 0.01);
  Positions start(1, 3);
  start.row(0) = (c.surface_point + 0.002 * c.normal).transpose();
  friction.lag(start, 0.19, 0.2);
  // The normal force is lagged at the start point and time (t = 0.19).
  const double lambda =
      2.0 * params.stiffness * (params.thickness - c.collider->sample(start.row(0).transpose(), 0.19).distance);
  ASSERT_GT(lambda, 0.0);
  for (double slide : {1e-7, 1e-5, 1e-3, 1.0}) {
    const Vec3 x = c.collider->motion().carry(start.row(0).transpose(), 0.19, 0.2) +
                   slide * c.normal.unitOrthogonal();
    const double f = friction.local_gradient(0, x).norm();
    EXPECT_LE(f, 0.4 * lambda * (1 + 1e-6));
    if (slide >= 1e-3) {
      EXPECT_NEAR(f, 0.4 * lambda, 1e-3 * lambda);  // sliding: mu lambda
    }
  }
}

}  // namespace
}  // namespace impulse::testing
