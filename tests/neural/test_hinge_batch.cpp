// hinge_angles_batch (neural/hinge_batch.hpp) against the scalar formulas of
// sim/dihedral_angle.hpp, which it evaluates eight hinges at a time with
// libmvec's vector atan2.
#include <gtest/gtest.h>

#include <cmath>

#include "neural/hinge_batch.hpp"
#include "tests/support/test_meshes.hpp"

namespace impulse::testing {
namespace {

TEST(HingeBatch, AnglesAndGradientsAreTheScalarOnesWithinRounding) {
  // 13 random hinges (a full batch and a partial one), then a degenerate
  // hinge (x2 on the edge) and a zero-length edge.
  const int n = 15;
  Positions x(4 * n, 3);
  const Eigen::VectorXd r = random_vector(12 * n, 7, 1.0);
  for (int i = 0; i < 4 * n; ++i) x.row(i) = r.segment<3>(3 * i).transpose();
  x.row(4 * 13 + 2) = 0.3 * x.row(4 * 13) + 0.7 * x.row(4 * 13 + 1);
  x.row(4 * 14 + 1) = x.row(4 * 14);
  std::vector<std::array<int, 4>> hinges;
  for (int h = 0; h < n; ++h) hinges.push_back({4 * h, 4 * h + 1, 4 * h + 2, 4 * h + 3});
  int checked = 0;
  for (int first = 0; first < n; first += kHingeBatch) {
    const int count = std::min(kHingeBatch, n - first);
    double theta[kHingeBatch];
    bool valid[kHingeBatch];
    HingeGradient gradient[kHingeBatch];
    hinge_angles_batch(x, &hinges[first], count, theta, valid, gradient);
    for (int k = 0; k < count; ++k) {
      const auto& v = hinges[first + k];
      double expected = 0;
      HingeGradient g;
      const bool ok = dihedral_angle_and_gradient<double>(x.row(v[0]).transpose(), x.row(v[1]).transpose(),
                                                          x.row(v[2]).transpose(), x.row(v[3]).transpose(),
                                                          &expected, &g);
      SCOPED_TRACE("hinge " + std::to_string(first + k));
      ASSERT_EQ(valid[k], ok);
      if (!ok) {
        EXPECT_EQ(gradient[k].norm(), 0.0);
        continue;
      }
      EXPECT_NEAR(theta[k], expected, 1e-14 * (1 + std::abs(expected)));
      EXPECT_GT(std::abs(theta[k]), 1e-3);
      EXPECT_LE((gradient[k] - g).norm(), 1e-12 * g.norm());
      EXPECT_GT(g.norm(), 0.1);
      ++checked;
    }
  }
  EXPECT_EQ(checked, 13);
}

}  // namespace
}  // namespace impulse::testing
