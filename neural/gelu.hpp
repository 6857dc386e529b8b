#pragma once
// GELU(x) = x Phi(x) = x (1 + erf(x / sqrt 2)) / 2 [Hendrycks & Gimpel 2016],
// PyTorch's default (exact, erf) form, on float32.
//
// erf comes from a table of 32 cubics on [0, 4) (neural/erf_table.inc,
// written by tools/fit_erf_table.py): interval k = floor(8 |z|), t = 8 |z| - k,
// erf(z) = sign(z) min(1, c0[k] + t (c1[k] + t (c2[k] + t c3[k]))), and 1 at
// and beyond |z| = 4 (erf(4) = 1 - 1.5e-8). With AVX-512 each coefficient of 16
// elements is one two-table permute (vpermt2ps), three FMAs evaluate the
// cubic, and there is no division. Against GELU in double precision on
// [-8, 8] it is within 3.7e-7 (Eigen's rational erf, used before: 1.5e-6;
// libm's erff: 4.5e-7) and 25 % faster than Eigen's on a 128 x 128 block
// (docs/performance.md, "GELU from a table of cubics").
//
// In a build without AVX-512 (IMPULSE_NATIVE=OFF) the same table runs one
// float at a time, h erf and h + (h erf) rounded apart: within 4.8e-7.
//
// Every element goes through the same instructions wherever it lies in the
// array (tails are masked, not a scalar loop), so equal inputs give bitwise
// equal outputs.
#include <cstdint>

#include <Eigen/Core>

namespace impulse {

/// GELU in place on n floats, on the calling thread.
void gelu_inplace(float* p, long n);
/// rows[i] = GELU(rows[i] + bias) for n contiguous rows of bias.size() floats:
/// one pass, bitwise add_bias_rows and gelu_inplace one after the other.
void bias_gelu_rows(const Eigen::VectorXf& bias, float* rows, long n);
/// out[i] = bf16(GELU(rows[i] + bias)) for n contiguous rows of bias.size()
/// floats (a multiple of 16), rounded as floats_to_bf16 rounds
/// (neural/bf16.hpp): bitwise bias_gelu_rows and then floats_to_bf16, in one
/// pass, for a product that takes its input in bf16. Returns false, writing
/// nothing, in a build without AVX-512 BF16 (IMPULSE_NATIVE=OFF, or another
/// CPU) or for other widths: the caller then runs the two passes.
bool bias_gelu_rows_to_bf16(const Eigen::VectorXf& bias, const float* rows, long n, uint16_t* out);
/// erf(z) from the same table, one float at a time (tests, the build without AVX-512).
float erf_from_table(float z);

}  // namespace impulse
