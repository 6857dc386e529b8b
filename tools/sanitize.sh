#!/usr/bin/env bash
# The unit tests under AddressSanitizer and UndefinedBehaviorSanitizer (the
# "sanitize" CMake preset, build-sanitize/). Any report fails the run.
#   bash tools/sanitize.sh            # configure, build, ctest -L unit
#   bash tools/sanitize.sh -R Cli     # extra arguments go to ctest
set -euo pipefail
cd "$(dirname "$0")/.."
cmake --preset sanitize >/dev/null
cmake --build --preset sanitize -j "$(nproc)"
ctest --preset sanitize -j "$(nproc)" "$@"
