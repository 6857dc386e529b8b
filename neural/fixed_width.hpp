#pragma once
// Row loops at a width known at compile time. The networks' per-row work
// (LayerNorm, bias adds, the gathers of node terms onto edges, the sums of
// messages at receivers, the pooling of edge directions) runs over rows of
// `latent` floats; with the width a compile-time constant, Eigen unrolls each
// row into a few full AVX-512 registers instead of a loop with a remainder
// (at latent 32 these passes took a third of a small cloth step, perf,
// docs/performance.md "Small graphs").
#include <Eigen/Core>
#include <type_traits>

namespace impulse {

/// Calls f(std::integral_constant<int, W>()) with W = width for the latent
/// sizes the networks ship and train at (16, 32, 64, 128), and with
/// W = Eigen::Dynamic for any other width.
template <class F>
decltype(auto) with_fixed_width(long width, F&& f) {
  switch (width) {
    case 16: return f(std::integral_constant<int, 16>());
    case 32: return f(std::integral_constant<int, 32>());
    case 64: return f(std::integral_constant<int, 64>());
    case 128: return f(std::integral_constant<int, 128>());
    default: return f(std::integral_constant<int, Eigen::Dynamic>());
  }
}

/// The float row of `width` entries at p, as an Eigen array of compile-time size W
/// (W == Eigen::Dynamic: a run-time size).
template <int W>
using RowArray = Eigen::Map<Eigen::Array<float, W, 1>>;
template <int W>
using ConstRowArray = Eigen::Map<const Eigen::Array<float, W, 1>>;

}  // namespace impulse
