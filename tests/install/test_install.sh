#!/usr/bin/env bash
# `cmake --install` into a fresh prefix, then the installed impulse, run from
# another directory, finds its shipped weights and its report generator there
# (io/install_layout.hpp), with an output path holding a space, a quote and a $.
# Usage: test_install.sh BUILD_DIR CMAKE
set -euo pipefail
build=$1 cmake=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
prefix="$work/prefix"
"$cmake" --install "$build" --prefix "$prefix" > "$work/install.log"
impulse="$prefix/bin/impulse"
for f in assets/weights/momentum_gnn_solid.h5 python/impulse/report.py scenes/paper/armadillo.json; do
  [ -f "$prefix/share/impulse/$f" ] || { echo "not installed: share/impulse/$f"; exit 1; }
done
[ -x "$prefix/bin/impulse-file-reader" ] || { echo "not installed: bin/impulse-file-reader"; exit 1; }
[ -x "$prefix/bin/impulse-msh-reader" ] || { echo "not installed: bin/impulse-msh-reader"; exit 1; }
[ -x "$prefix/bin/impulse-main" ] || { echo "not installed: bin/impulse-main"; exit 1; }
for m in impulse_mesher.so impulse_level_set.so; do
  [ -f "$prefix/lib/$m" ] || { echo "not installed: lib/$m"; exit 1; }
done
mkdir "$work/elsewhere" && cd "$work/elsewhere"
cat > cube.json <<'SCENE'
{"time": {"dt": 0.01, "steps": 4},
 "bodies": [{"type": "solid", "mesh": {"primitive": "box", "size": [0.2, 0.2, 0.2], "resolution": 0.1},
             "initial_velocity": {"angular": [0, 2, 0]}}]}
SCENE
out="$work/it's a \$HOME dir"
"$impulse" run cube.json --stepper momentum-gnn --out "$out/run"
[ -f "$out/run/trajectory.h5" ] || { echo "impulse run wrote no trajectory in $out/run"; exit 1; }
"$impulse" compare cube.json --steppers ie,momentum-gnn --no-speed-sweep --gap-samples 2 --out "$out/cmp"
for f in summary.json report.md speed_error.png; do
  [ -s "$out/cmp/$f" ] || { echo "impulse compare wrote no $f in $out/cmp"; exit 1; }
done
# The network's default weights came from the prefix, not from the source tree.
/usr/bin/python3 - "$out/cmp/summary.json" "$prefix" <<'PY'
import json, sys
weights = json.load(open(sys.argv[1]))["steppers"]["momentum-gnn"]["options"]["weights"]
assert weights.startswith(sys.argv[2] + "/share/impulse/assets/weights/"), weights
PY
# Reading a file the installed program did not write runs the installed file
# reader (the one beside it, io/install_layout.hpp), not the build tree's: a
# wrapper in its place logs each call.
reader="$prefix/bin/impulse-file-reader"
mv "$reader" "$reader.real"
printf '#!/bin/sh\necho "$@" >> "%s"\nexec "%s" "$@"\n' "$work/reader_calls" "$reader.real" > "$reader"
chmod +x "$reader"
"$impulse" info "$out/run/trajectory.h5" > /dev/null
grep -q "^trajectory $out/run/trajectory.h5\$" "$work/reader_calls" \
  || { echo "the installed impulse did not run $reader for $out/run/trajectory.h5"; exit 1; }
# A mesh collider through the installed level-set module (io/install_layout.hpp
# finds <prefix>/lib beside <prefix>/bin first).
"$impulse" validate "$prefix/share/impulse/scenes/examples/torus_mesh_collider.json" > "$work/validate.log" \
  || { echo "the installed impulse could not build a mesh collider:"; cat "$work/validate.log"; exit 1; }
echo "installed impulse ran from $PWD, weights and report from $prefix"
