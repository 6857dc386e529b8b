#include "neural/rest_input_test.hpp"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>

#include "neural/features.hpp"

namespace impulse {
namespace {

/// Preimage intervals narrower than this (on either side) are not used: the
/// bounds below spend half of each interval on rounding of a few units of
/// 1.1e-16, so they need it to be far wider than that.
constexpr double kMinHalfWidth = 1e-13;
/// How far from the rest value the preimage is searched (and so the widest it
/// is taken to be); strains within it keep l / L in [0.5, 2], where q - 1 is exact.
constexpr double kSearchSpan = 0.25;
/// The unit roundoff of double.
constexpr double kUnitRoundoff = std::numeric_limits<double>::epsilon() / 2;

/// The doubles in the order of their values, as integers (-0 and +0 both 0).
int64_t ordered_key(double v) {
  int64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  return bits >= 0 ? bits : -(bits & std::numeric_limits<int64_t>::max());
}

double from_ordered_key(int64_t key) {
  const uint64_t bits = key >= 0 ? uint64_t(key) : (uint64_t(-key) | (uint64_t(1) << 63));
  double v;
  std::memcpy(&v, &bits, sizeof v);
  return v;
}

uint32_t float_bits(float f) {
  uint32_t b;
  std::memcpy(&b, &f, sizeof b);
  return b;
}

/// The farthest double from `inside` towards `outside` for which same(v) holds,
/// given same(inside); same is true on an interval (the normalization is monotone).
template <class Same>
double interval_end(double inside, double outside, Same same) {
  if (same(outside)) return outside;
  int64_t in = ordered_key(inside), out = ordered_key(outside);
  while (in - out > 1 || out - in > 1) {
    const int64_t mid = in + (out - in) / 2;
    (same(from_ordered_key(mid)) ? in : out) = mid;
  }
  return from_ordered_key(in);
}

/// (L (1 + s))^2 per edge: the squared length at strain s.
std::vector<double> squared_length_at_strain(const MeshGraph& g, double s) {
  std::vector<double> out(g.edges.size());
  for (size_t e = 0; e < g.edges.size(); ++e) out[e] = std::pow(g.rest_length[e] * (1.0 + s), 2);
  return out;
}

}  // namespace

double RestPreimage::half_width(double rest_value) const { return std::min(rest_value - lo, hi - rest_value); }

RestPreimage rest_preimage(const NetworkWeights& w, int column, double rest_value) {
  const uint32_t rest_bits = float_bits(normalized_edge_feature(w, rest_value, column));
  auto same = [&](double v) { return float_bits(normalized_edge_feature(w, v, column)) == rest_bits; };
  RestPreimage p;
  p.usable = (rest_bits & 0x7fffffffu) != 0;  // not a zero of either sign
  p.lo = p.hi = rest_value;
  if (!p.usable) return p;
  p.lo = interval_end(rest_value, rest_value - kSearchSpan, same);
  p.hi = interval_end(rest_value, rest_value + kSearchSpan, same);
  return p;
}

RestInputTest::RestInputTest(const MeshGraph& g, const NetworkWeights& w)
    : g_(g), shell_(w.body == NetworkBody::Shell), volume_ratio_(w.reads_volume_ratio()) {
  // Columns 1 and 2: strain at x_m and at the step's start (the layer geometry
  // normalizes x^(l-1)'s strain like column 1); 3: dihedral deviation.
  const RestPreimage strain_m = rest_preimage(w, 1, 0.0), strain_n = rest_preimage(w, 2, 0.0);
  usable_ = strain_m.usable && strain_n.usable && strain_m.half_width(0.0) >= kMinHalfWidth &&
            strain_n.half_width(0.0) >= kMinHalfWidth;
  strain_m_lo_ = squared_length_at_strain(g, strain_m.lo / 2);
  strain_m_hi_ = squared_length_at_strain(g, strain_m.hi / 2);
  strain_n_lo_ = squared_length_at_strain(g, strain_n.lo / 2);
  strain_n_hi_ = squared_length_at_strain(g, strain_n.hi / 2);
  if (shell_) {
    const RestPreimage dihedral = rest_preimage(w, 3, 0.0);
    usable_ = usable_ && dihedral.usable && dihedral.half_width(0.0) >= kMinHalfWidth;
    kappa_ = dihedral.half_width(0.0) / 2;
    for (double theta : g.rest_angle) {
      rest_cos_.push_back(std::cos(theta));
      rest_sin_.push_back(std::sin(theta));
    }
  }
  if (volume_ratio_) {
    const RestPreimage ratio = rest_preimage(w, w.volume_ratio_column(), 1.0);
    usable_ = usable_ && ratio.usable && ratio.half_width(1.0) >= kMinHalfWidth;
    ratio_lo_ = 1.0 + (ratio.lo - 1.0) / 2;
    ratio_hi_ = 1.0 + (ratio.hi - 1.0) / 2;
  }
}

bool RestInputTest::holds(const Positions& x_m, const Positions& x_start) const {
  return usable_ && squared_lengths_within(x_m, strain_m_lo_, strain_m_hi_) &&
         squared_lengths_within(x_start, strain_n_lo_, strain_n_hi_) && (!shell_ || hinges_within(x_m)) &&
         (!volume_ratio_ || volume_ratios_within(x_m));
}

// Serial, to stop at the first edge outside: a deformed body fails at once.
bool RestInputTest::squared_lengths_within(const Positions& x, const std::vector<double>& lo,
                                           const std::vector<double>& hi) const {
  const double* p = x.data();
  bool inside = true;
  for (size_t e = 0; e < g_.edges.size() && inside; ++e) {
    const double* a = p + 3 * g_.edges[e][0];
    const double* b = p + 3 * g_.edges[e][1];
    const double d[3] = {a[0] - b[0], a[1] - b[1], a[2] - b[2]};
    const double d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
    inside = d2 >= lo[e] && d2 <= hi[e];  // NaN fails too
  }
  return inside;
}

// The angle's arguments as sim/dihedral_angle.hpp forms them (e = x1 - x0,
// a = x2 - x0, b = x3 - x0, n_A = e x a, n_B = b x e, y = (n_A x n_B).e / |e|,
// x = n_A.n_B), rotated by -theta_rest. eps bounds how far another evaluation
// order (FMA contraction) or the rotation can move y' and x': the error of a
// normal's components is at most 4 u |e| |a| (or |b|), so that of y and x at
// most 8 u |e| (|a| |n_B| + |b| |n_A|) + 8 u |n_A| |n_B|, here with 1-norms
// (>= 2-norms) and doubled.
bool RestInputTest::hinges_within(const Positions& xs) const {
  const double* p = xs.data();
  bool inside = true;
  for (size_t h = 0; h < g_.hinges.size() && inside; ++h) {
    const auto& v = g_.hinges[h];
    const double* x0 = p + 3 * v[0];
    double e[3], a[3], b[3];
    for (int k = 0; k < 3; ++k) {
      e[k] = p[3 * v[1] + k] - x0[k];
      a[k] = p[3 * v[2] + k] - x0[k];
      b[k] = p[3 * v[3] + k] - x0[k];
    }
    const double nA[3] = {e[1] * a[2] - e[2] * a[1], e[2] * a[0] - e[0] * a[2], e[0] * a[1] - e[1] * a[0]};
    const double nB[3] = {b[1] * e[2] - b[2] * e[1], b[2] * e[0] - b[0] * e[2], b[0] * e[1] - b[1] * e[0]};
    const double m[3] = {nA[1] * nB[2] - nA[2] * nB[1], nA[2] * nB[0] - nA[0] * nB[2], nA[0] * nB[1] - nA[1] * nB[0]};
    const double e2 = e[0] * e[0] + e[1] * e[1] + e[2] * e[2];
    const double y = (m[0] * e[0] + m[1] * e[1] + m[2] * e[2]) / std::sqrt(e2);
    const double x = nA[0] * nB[0] + nA[1] * nB[1] + nA[2] * nB[2];
    auto norm1 = [](const double* u) { return std::abs(u[0]) + std::abs(u[1]) + std::abs(u[2]); };
    const double eps = 32 * kUnitRoundoff *
                       (norm1(e) * (norm1(a) * norm1(nB) + norm1(b) * norm1(nA)) + norm1(nA) * norm1(nB));
    const double y_rest = y * rest_cos_[h] - x * rest_sin_[h];
    const double x_rest = x * rest_cos_[h] + y * rest_sin_[h];
    inside = x_rest - eps > 0 && std::abs(y_rest) + eps <= kappa_ * (x_rest - eps);  // NaN fails too
  }
  return inside;
}

bool RestInputTest::volume_ratios_within(const Positions& x) const {
  for (size_t t = 0; t < g_.tets.size(); ++t) {
    const double J = signed_tet_volume(x, g_.tets[t]) / g_.tet_rest_volume[t];
    if (!(J >= ratio_lo_ && J <= ratio_hi_)) return false;
  }
  return true;
}

}  // namespace impulse
