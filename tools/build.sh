#!/usr/bin/env bash
# Configures and builds impulse (Release) into build/. Binaries land in build/bin.
# The build is for this machine's CPU (-march=native, CMake option
# IMPULSE_NATIVE): the networks' pointwise passes (GELU, LayerNorm, bias, the
# gathers) are Eigen code, vectorized only as wide as the compiler is allowed
# (SSE2 by default; AVX-512 here, 2.7x faster on them, docs/performance.md).
# For a binary that runs on any x86-64, configure with -DIMPULSE_NATIVE=OFF.
set -euo pipefail
cd "$(dirname "$0")/.."
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [ ! -f build/CMakeCache.txt ]; then
  cmake -S . -B build "${generator[@]}" -DCMAKE_BUILD_TYPE=Release -DIMPULSE_NATIVE=ON
fi
cmake --build build -j "$(nproc)"
