// bfloat16 conversions (neural/bf16.hpp): the vector conversions round to
// nearest even as to_bf16 does (ties included), back to float is exact, and
// add_into_bf16 rounds the float32 sum once; lengths that end in a partial
// vector included.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "neural/bf16.hpp"

namespace impulse::testing {
namespace {

std::vector<float> test_values(long n) {
  std::mt19937 rng(7);
  std::normal_distribution<float> normal(0.0f, 3.0f);
  std::vector<float> v(static_cast<size_t>(n));
  for (float& x : v) x = normal(rng);
  v[0] = 1.0f + 1.0f / 256.0f;  // a tie between 1 and 1 + 2^-7: rounds to the even 1
  v[1] = 1.0f + 3.0f / 256.0f;  // a tie rounding up to the even 1 + 2^-6
  v[2] = -0.0f;
  return v;
}

TEST(Bf16, ConversionsRoundToNearestEvenAndBackIsExact) {
  for (long n : {3L, 16L, 37L, 128L}) {
    const std::vector<float> x = test_values(n);
    std::vector<uint16_t> b(static_cast<size_t>(n));
    floats_to_bf16(x.data(), n, b.data());
    std::vector<float> back(static_cast<size_t>(n));
    bf16_to_floats(b.data(), n, back.data());
    for (long i = 0; i < n; ++i) {
      EXPECT_EQ(b[size_t(i)], to_bf16(x[size_t(i)])) << "element " << i << " of " << n;
      EXPECT_EQ(back[size_t(i)], from_bf16(b[size_t(i)]));
      EXPECT_LE(std::abs(back[size_t(i)] - x[size_t(i)]), std::abs(x[size_t(i)]) / 256.0f);
    }
  }
  EXPECT_EQ(from_bf16(to_bf16(1.0f + 1.0f / 256.0f)), 1.0f);
  EXPECT_EQ(from_bf16(to_bf16(1.0f + 3.0f / 256.0f)), 1.0f + 4.0f / 256.0f);
}

TEST(Bf16, AddIntoRoundsTheFloatSumOnce) {
  const long n = 37;
  const std::vector<float> s0 = test_values(n), m = test_values(2 * n);
  std::vector<uint16_t> s(static_cast<size_t>(n));
  floats_to_bf16(s0.data(), n, s.data());
  const std::vector<uint16_t> before = s;
  add_into_bf16(m.data() + n, n, s.data());
  long changed = 0;
  for (long i = 0; i < n; ++i) {
    EXPECT_EQ(s[size_t(i)], to_bf16(from_bf16(before[size_t(i)]) + m[size_t(n + i)])) << "element " << i;
    changed += s[size_t(i)] != before[size_t(i)];
  }
  EXPECT_GT(changed, n / 2);
}

}  // namespace
}  // namespace impulse::testing
