#!/usr/bin/env bash
# The repository is self-contained (issue 25): its tracked files alone, copied
# into an empty directory with no sibling shared/ (nor anything else beside
# them), configure, build the benchmarks, and `ie_armadillo --steps 1` runs
# with its defaults (the Armadillo mesh from the copy's own assets/).
# Usage: test_repository_copy.sh SOURCE_DIR CMAKE
set -euo pipefail
source=$1 cmake=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
copy="$work/lonely/impulse"
mkdir -p "$copy"
# The tracked files only (not build trees, data or runs): what a clone holds.
git -C "$source" ls-files -z | (cd "$source" && xargs -0 cp --parents -t "$copy")
[ ! -e "$work/lonely/shared" ] || { echo "the copy has a sibling shared/"; exit 1; }
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
"$cmake" -S "$copy" -B "$copy/build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release \
  -DIMPULSE_BUILD_TESTS=OFF -DIMPULSE_BUILD_PYTHON=OFF > "$work/configure.log" ||
  { cat "$work/configure.log"; exit 1; }
"$cmake" --build "$copy/build" -j "$(nproc)" --target ie_armadillo neural_steppers > "$work/build.log" ||
  { tail -50 "$work/build.log"; exit 1; }
cd "$work"  # neither the copy nor the source tree
"$copy/build/bin/ie_armadillo" --steps 1 | tee "$work/run.log"
grep -q "armadillo: .* vertices" "$work/run.log" || { echo "ie_armadillo did not load the Armadillo"; exit 1; }
echo "a copy of the repository alone built its benchmarks and ran ie_armadillo"
