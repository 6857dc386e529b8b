#pragma once
// bfloat16 numbers (the upper 16 bits of a float32) and the conversions the
// bf16 option (NeuralOptions::bf16) uses: products' inputs, and the directed
// edges' latents, which that option stores in bf16 between layers
// (neural/graph_network.hpp).
#include <cstdint>

namespace impulse {

/// float -> bfloat16, round to nearest even (the upper 16 bits of the float
/// after adding half an ulp of bf16 and the tie-breaking bit); NaN stays NaN.
uint16_t to_bf16(float f);
/// bfloat16 -> float, exact.
float from_bf16(uint16_t b);

/// n floats to bf16, round to nearest even. With AVX-512 BF16, vcvtne2ps2bf16
/// 32 at a time and vcvtneps2bf16 on a masked tail, so that every element
/// goes through the same instruction: it treats float denormals as zero and
/// flushes bf16 denormals (|x| < 1.2e-38), where to_bf16 keeps them; the two
/// agree everywhere else. to_bf16 in a loop (vectorized by the compiler into
/// shifts, masks and permutes) took 16 % of the Armadillo's bf16 product time
/// at latent 128 (docs/performance.md).
void floats_to_bf16(const float* x, long n, uint16_t* out);
/// n bf16 numbers to floats, exact.
void bf16_to_floats(const uint16_t* b, long n, float* out);
/// s[i] <- bf16(float(s[i]) + m[i]) for n elements: the sum in float32, one
/// rounding to bf16 (as floats_to_bf16 rounds).
void add_into_bf16(const float* m, long n, uint16_t* s);

}  // namespace impulse
