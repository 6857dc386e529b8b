// Each internal energy: zero energy and force at rest; unchanged under a random
// rotation plus translation; internal forces sum to zero force and zero torque.
#include <gtest/gtest.h>

#include "tests/support/energy_cases.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

std::vector<EnergyCase> internal_cases() {
  std::vector<EnergyCase> out;
  for (auto& c : all_energy_cases())
    if (c.internal) out.push_back(c);
  return out;
}

class EnergyInvariants : public ::testing::TestWithParam<int> {};

TEST_P(EnergyInvariants, ZeroEnergyAndForceAtRest) {
  const EnergyCase c = internal_cases()[GetParam()];
  SCOPED_TRACE(c.name);
  EXPECT_NEAR(c.energy->value(c.rest), 0.0, 1e-12);
  const Positions x = deformed_state(c.rest, 3, 1.3, 0.03);
  const double deformed = c.energy->value(x);
  EXPECT_GT(deformed, 1e-6) << "a deformed state must have positive energy";
  EXPECT_LT(c.energy->gradient(c.rest).norm(), 1e-9 * c.energy->gradient(x).norm());
}

TEST_P(EnergyInvariants, InvariantUnderRigidMotion) {
  const EnergyCase c = internal_cases()[GetParam()];
  SCOPED_TRACE(c.name);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Positions x = deformed_state(c.rest, seed, seed % 2 ? 1.4 : 0.7, 0.03);
    const Mat3 R = random_rotation(seed + 50);
    const Vec3 t = random_vector(3, seed + 60, 5.0);
    Positions y(x.rows(), 3);
    for (int i = 0; i < x.rows(); ++i) y.row(i) = (R * x.row(i).transpose() + t).transpose();
    const double ex = c.energy->value(x), ey = c.energy->value(y);
    EXPECT_GT(ex, 0.0);
    EXPECT_NEAR(ey, ex, 1e-9 * ex);
  }
}

TEST_P(EnergyInvariants, ForcesSumToZeroForceAndTorque) {
  const EnergyCase c = internal_cases()[GetParam()];
  SCOPED_TRACE(c.name);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Positions x = deformed_state(c.rest, seed, seed % 2 ? 1.4 : 0.7, 0.03);
    const Eigen::VectorXd g = c.energy->gradient(x);
    Vec3 force = Vec3::Zero(), torque = Vec3::Zero();
    double scale = 0.0;
    for (int i = 0; i < x.rows(); ++i) {
      const Vec3 f = -g.segment<3>(3 * i);
      force += f;
      torque += x.row(i).transpose().cross(f);
      scale += f.norm() * (1.0 + x.row(i).norm());
    }
    ASSERT_GT(scale, 0.0);
    EXPECT_LT(force.norm(), 1e-10 * scale);
    EXPECT_LT(torque.norm(), 1e-10 * scale);
  }
}

INSTANTIATE_TEST_SUITE_P(InternalEnergies, EnergyInvariants,
                         ::testing::Range(0, static_cast<int>(internal_cases().size())),
                         [](const ::testing::TestParamInfo<int>& info) {
                           return internal_cases()[info.param].name;
                         });

}  // namespace
}  // namespace impulse::testing
