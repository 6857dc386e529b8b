#!/usr/bin/env bash
# Runs every paper scene (scenes/paper/*.json) with the given steppers (default:
# ie and momentum-gnn, the shipped weights) and writes a contact sheet per scene
# to docs/scenes/<scene>.png (one row per stepper), as shown in docs/scenes.md.
#
#   tools/render-paper-scenes.sh [stepper,stepper,...] [scene ...]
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
    build/bin/impulse run "$scene" --stepper "$s" --out "$dir" --force --quiet || echo "   ($s stopped early; drawing its finished frames)"
    files+=("$dir/trajectory.h5")
  done
  follow=()
  [ "$name" = cloth_release ] && follow=(--follow)  # a 4.9 m fall: centre each snapshot on the cloth
  /usr/bin/python3 -m impulse.contact_sheet "${files[@]}" --frames 6 --title "$name" "${follow[@]}" --out "docs/scenes/$name.png"
done
