#!/usr/bin/env bash
# cmake/LinkRule.cmake fails a configuration where a reader reaches a forbidden
# library (through a $<LINK_ONLY:...> edge) and passes the same graph without
# that edge (tests/cmake/link_rule/CMakeLists.txt). The real rule on impulse::io
# is checked by every configuration of impulse itself.
# Usage: test_link_rule.sh SOURCE_DIR CMAKE
set -euo pipefail
source=$1 cmake=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
if "$cmake" -S "$source/tests/cmake/link_rule" -B "$work/broken" -DIMPULSE_SOURCE_DIR="$source" \
     -DBREAK_RULE=ON > "$work/broken.log" 2>&1; then
  echo "the broken link graph configured; the rule did not fire"; exit 1
fi
grep -q "layout rule broken: reader links fake_gmsh" "$work/broken.log" ||
  { cat "$work/broken.log"; echo "failed for another reason"; exit 1; }
"$cmake" -S "$source/tests/cmake/link_rule" -B "$work/clean" -DIMPULSE_SOURCE_DIR="$source" \
  -DBREAK_RULE=OFF > "$work/clean.log" 2>&1 || { cat "$work/clean.log"; exit 1; }
echo "the link rule fires on a reader that links the mesher, and only then"
