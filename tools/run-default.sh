#!/usr/bin/env bash
# The main job: set up, build, and run the default scene. Until the neural
# steppers land (issue 5), it runs the reference stepper only and prints its
# summary (momentum drift, ms per step).
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
exec ./build/bin/impulse run scenes/examples/spinning_cube.json --out out/default --force
