#!/usr/bin/env bash
# Fuzzes the readers of untrusted input with libFuzzer (clang, AddressSanitizer
# and UndefinedBehaviorSanitizer; the "fuzz" CMake preset, build-fuzz/):
#
#   bash tools/fuzz.sh [SECONDS] [TARGET ...]
#
# SECONDS per target (default 60); targets: scene_parser msh_reader
# weights_reader dataset_reader (default: all). Each starts from its seeds
# (fuzz/seeds/TARGET) plus the bad-input corpus (tests/data/bad), keeps what it
# learns in build-fuzz/corpus/TARGET, and writes any crashing input to
# build-fuzz/crashes/TARGET/. Exits non-zero if any target crashed; a crash
# found belongs in tests/data/bad/ with its expected error (docs/robustness.md).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(scene_parser msh_reader weights_reader dataset_reader)

if ! command -v clang++ >/dev/null; then
  echo "== installing clang (libFuzzer)"
  apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang >/dev/null
fi
cmake --preset fuzz >/dev/null
cmake --build --preset fuzz -j "$(nproc)" --target "${targets[@]/#/fuzz_}"

declare -A extra=([scene_parser]="tests/data/bad/scenes" [msh_reader]="tests/data/bad/meshes"
                  [weights_reader]="tests/data/bad/hdf5" [dataset_reader]="tests/data/bad/hdf5")
failed=0
for t in "${targets[@]}"; do
  corpus="build-fuzz/corpus/$t" crashes="build-fuzz/crashes/$t"
  mkdir -p "$corpus" "$crashes"
  cp -n fuzz/seeds/"$t"/* "$corpus"/ 2>/dev/null || true
  cp -n "${extra[$t]}"/* "$corpus"/ 2>/dev/null || true
  echo "== fuzz_$t for $seconds s"
  # allocator_may_return_null: a huge malloc returns NULL, as in a release
  # build, so that HDF5's own handling of it is what gets tested.
  if ! ASAN_OPTIONS=detect_leaks=0:allocator_may_return_null=1 build-fuzz/bin/fuzz_"$t" "$corpus" \
        -max_total_time="$seconds" -timeout=20 -rss_limit_mb=4096 -malloc_limit_mb=1000000 -max_len=65536 \
        -artifact_prefix="$crashes/" -print_final_stats=1 \
        > "build-fuzz/fuzz_$t.log" 2>&1; then
    echo "fuzz_$t: CRASH, see build-fuzz/fuzz_$t.log and $crashes/"
    failed=1
  fi
  grep -E "^stat::number_of_executed_units|^stat::peak_rss_mb|cov:" "build-fuzz/fuzz_$t.log" | tail -3
done
exit $failed
