#!/usr/bin/env bash
# The main job: set up, build, and compare the reference stepper with the neural
# steppers on the default scene (a free-flying, spinning soft cube), printing the
# comparison table (momentum drift, error against a tight IE reference, speed)
# and writing out/default/{summary.json, report.md, *.png}.
#
# The networks use the shipped weights in assets/weights/ when they exist;
# otherwise this script makes untrained ones (impulse weights init), and the
# comparison then shows momentum conservation, not accuracy.
set -euo pipefail
cd "$(dirname "$0")/.."
bash tools/setup.sh
bash tools/build.sh
out=out/default
mkdir -p "$out"
weights=""
for net in momentum-gnn mgn; do
  file="assets/weights/${net//-/_}_solid.h5"
  if [ ! -f "$file" ]; then
    file="$out/untrained_${net}_solid.h5"
    echo "no shipped $net weights for solids: using untrained ones ($file)"
    ./build/bin/impulse weights init --model "$net" --body solid --latent 32 --layers 4 --seed 0 --scale 0.05 \
      --out "$file" --force >/dev/null
  fi
  weights="$weights,$net=$file"
  [ "$net" = mgn ] && weights="$weights,mgn-vp=$file"
done
# The families of the speed-error plot (docs/cli.md): ie (with its tolerance
# sweep), ie-qn at fixed iteration counts, momentum-gnn refined by 0-5 ie-qn
# iterations, and the MeshGraphNets baselines.
exec ./build/bin/impulse compare scenes/examples/spinning_cube.json \
  --steppers 'ie,ie-qn:iterations=1|2|5|10,momentum-gnn:refine_iterations=0|1|2|5,momentum-gnn:line_search=false,mgn,mgn-vp' \
  --steps 60 --weights "${weights#,}" --out "$out" --force
