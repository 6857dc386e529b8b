#include "neural/hinge_batch.hpp"

#include <immintrin.h>

#include <algorithm>
#include <cmath>

// glibc's vector atan2 (libmvec, glibc >= 2.35): the x86-64 vector ABI's names
// for atan2(y, x) over 8 lanes of AVX-512 and 2 lanes of SSE; both are
// resolved to the CPU's best implementation when the library loads.
extern "C" {
#ifdef __AVX512F__
__m512d _ZGVeN8vv_atan2(__m512d y, __m512d x);
#else
__m128d _ZGVbN2vv_atan2(__m128d y, __m128d x);
#endif
}

namespace impulse {
namespace {

constexpr int B = kHingeBatch;

void atan2_lanes(const double* y, const double* x, double* out) {
#ifdef __AVX512F__
  _mm512_storeu_pd(out, _ZGVeN8vv_atan2(_mm512_loadu_pd(y), _mm512_loadu_pd(x)));
#else
  for (int l = 0; l < B; l += 2) _mm_storeu_pd(out + l, _ZGVbN2vv_atan2(_mm_loadu_pd(y + l), _mm_loadu_pd(x + l)));
#endif
}

/// c = u x v, lane-wise (Eigen's cross: (u1 v2 - u2 v1, u2 v0 - u0 v2, u0 v1 - u1 v0)).
void cross(const double (&u)[3][B], const double (&v)[3][B], double (&c)[3][B]) {
  for (int l = 0; l < B; ++l) {
    c[0][l] = u[1][l] * v[2][l] - u[2][l] * v[1][l];
    c[1][l] = u[2][l] * v[0][l] - u[0][l] * v[2][l];
    c[2][l] = u[0][l] * v[1][l] - u[1][l] * v[0][l];
  }
}

void dot(const double (&u)[3][B], const double (&v)[3][B], double (&d)[B]) {
  for (int l = 0; l < B; ++l) d[l] = u[0][l] * v[0][l] + u[1][l] * v[1][l] + u[2][l] * v[2][l];
}

}  // namespace

void hinge_angles_batch(const Positions& x, const std::array<int, 4>* hinges, int count, double* theta,
                        bool* valid, HingeGradient* gradient) {
  // Lane l holds hinge min(l, count - 1): the padding lanes repeat the last one.
  alignas(64) double e[3][B], a[3][B], b[3][B];
  const double* p = x.data();
  for (int l = 0; l < B; ++l) {
    const std::array<int, 4>& h = hinges[std::min(l, count - 1)];
    for (int d = 0; d < 3; ++d) {
      const double x0 = p[3 * h[0] + d];
      e[d][l] = p[3 * h[1] + d] - x0;  // e = x1 - x0
      a[d][l] = p[3 * h[2] + d] - x0;  // x2 - x0
      b[d][l] = p[3 * h[3] + d] - x0;  // x3 - x0
    }
  }
  alignas(64) double nA[3][B], nB[3][B], m[3][B];
  alignas(64) double e2[B], len[B], nA2[B], nB2[B], me[B], y[B], c[B], angle[B];
  cross(e, a, nA);  // n_A = e x (x2 - x0)
  cross(b, e, nB);  // n_B = (x3 - x0) x e
  cross(nA, nB, m);
  dot(e, e, e2);
  dot(nA, nA, nA2);
  dot(nB, nB, nB2);
  dot(m, e, me);
  dot(nA, nB, c);
  bool ok[B];
  for (int l = 0; l < B; ++l) {
    len[l] = std::sqrt(e2[l]);
    y[l] = me[l] / len[l];
    // frame_is_degenerate: a zero edge, or a face with |n| <= kDegenerateHinge |e|^2.
    // (& rather than &&: no branch, so the loop vectorizes)
    ok[l] = (e2[l] > 0) & (std::sqrt(nA2[l]) > kDegenerateHinge * e2[l]) & (std::sqrt(nB2[l]) > kDegenerateHinge * e2[l]);
  }
  atan2_lanes(y, c, angle);
  for (int k = 0; k < count; ++k) {
    valid[k] = ok[k];
    theta[k] = angle[k];
  }
  if (!gradient) return;
  // frame_gradient: g2 = -|e| n_A / |n_A|^2, g3 = -|e| n_B / |n_B|^2,
  // g0 = -(1 - a2) g2 - (1 - a3) g3, g1 = -a2 g2 - a3 g3, a_k = (x_k - x0).e / |e|^2.
  alignas(64) double ae[B], be[B], g[12][B];
  dot(a, e, ae);
  dot(b, e, be);
  for (int l = 0; l < B; ++l) {
    const double s2 = -len[l] / nA2[l], s3 = -len[l] / nB2[l];
    const double a2 = ae[l] / e2[l], a3 = be[l] / e2[l];
    for (int d = 0; d < 3; ++d) {
      const double g2 = s2 * nA[d][l], g3 = s3 * nB[d][l];
      g[d][l] = -(1.0 - a2) * g2 - (1.0 - a3) * g3;
      g[3 + d][l] = -a2 * g2 - a3 * g3;
      g[6 + d][l] = g2;
      g[9 + d][l] = g3;
    }
  }
  for (int k = 0; k < count; ++k)
    for (int r = 0; r < 12; ++r) gradient[k][r] = ok[k] ? g[r][k] : 0.0;
}

}  // namespace impulse
