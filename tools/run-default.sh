#!/usr/bin/env bash
# The main job. Until scene files and the neural steppers land, it runs the
# reference implicit-Euler benchmark on the Armadillo.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
exec ./build/bin/ie_armadillo --steps 5
