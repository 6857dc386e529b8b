#!/usr/bin/env bash
# Runs every paper scene (scenes/paper/*.json) with the given steppers (default:
# ie and momentum-gnn, the shipped weights) and writes a contact sheet per scene
# to docs/scenes/<scene>.png (one row per stepper), as shown in docs/scenes.md.
#
#   tools/render-paper-scenes.sh [stepper,stepper,...] [scene ...]
#
# REUSE=1 keeps trajectories already in out/paper/ (rerun one stepper only by
# deleting its directory). The Armadillo runs for its first 0.3 s only (about
# 13 s per IE step here).
set -euo pipefail
cd "$(dirname "$0")/.."
steppers=${1:-ie,momentum-gnn}
shift || true
scenes=("$@")
[ ${#scenes[@]} -gt 0 ] || scenes=(scenes/paper/*.json)
export PYTHONPATH="$PWD/python:${PYTHONPATH:-}"
mkdir -p docs/scenes out/paper
for scene in "${scenes[@]}"; do
  name=$(basename "$scene" .json)
  files=()
  for s in ${steppers//,/ }; do
    dir="out/paper/${name}_${s}"
    echo "== $name with $s"
    length=()
    [ "$name" = armadillo ] && length=(--duration 0.3)
    if [ "${REUSE:-0}" = 1 ] && [ -f "$dir/trajectory.h5" ]; then
      echo "   (reusing $dir)"
    else
      build/bin/impulse run "$scene" --stepper "$s" --out "$dir" --force --quiet "${length[@]}" ||
        echo "   ($s stopped early; drawing its finished frames)"
    fi
    files+=("$dir/trajectory.h5")
  done
  follow=()
  [ "$name" = cloth_release ] && follow=(--follow)  # a 4.9 m fall: centre each snapshot on the cloth
  /usr/bin/python3 -m impulse.contact_sheet "${files[@]}" --frames 6 --title "$name" "${follow[@]}" --out "docs/scenes/$name.png"
done
