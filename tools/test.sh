#!/usr/bin/env bash
# The whole test suite: set-up (Debian packages), build, GoogleTest through
# ctest, and pytest once the Python package exists. Exits non-zero when
# anything fails.
set -euo pipefail
cd "$(dirname "$0")/.."

bash tools/setup.sh
bash tools/build.sh

# The suite's meshes are cached in the build tree, not in the user's home
# (mesh/mesh_cache.hpp); a fresh build starts it empty.
export IMPULSE_MESH_CACHE="$PWD/build/mesh-cache"

echo "== ctest"
ctest --test-dir build --output-on-failure --timeout 900 -j "$(nproc)" -L unit

if [ -d tests/python ] && ls tests/python/test_*.py >/dev/null 2>&1; then
  echo "== pytest"
  PYTHONPATH="$PWD/build/python:$PWD/python" /usr/bin/python3 -m pytest -q tests/python
fi
