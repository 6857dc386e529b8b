#!/usr/bin/env bash
# The full stability suite (tests/hard_cases, every case at its own length with
# every stepper that applies) and the table of docs/robustness.md, which it
# rewrites between the "hard-cases table" markers. Exits non-zero when a check
# fails (the table is still written).
#   bash tools/hard-cases.sh [--gtest_filter=...]
set -uo pipefail
cd "$(dirname "$0")/.."
cmake --build build -j "$(nproc)" --target impulse test_hard_cases_full >/dev/null || exit 1
table=build/hard_cases_table.md
rm -f "$table"
IMPULSE_HARD_CASES_TABLE="$table" build/bin/test_hard_cases_full "$@" | grep -E "^\[ +(OK|FAILED) +\]|PASSED|FAILED TEST"
status=${PIPESTATUS[0]}
/usr/bin/python3 - "$table" docs/robustness.md <<'PY'
import sys
rows, doc = open(sys.argv[1]).read(), open(sys.argv[2]).read()
begin, end = "<!-- hard-cases table begin -->", "<!-- hard-cases table end -->"
head = ("| case | stepper | completed | max energy ratio | max penetration (mm) | "
        "solver iterations mean / max | unconverged steps |\n|---|---|---|---:|---:|---:|---:|\n")
a, b = doc.index(begin) + len(begin), doc.index(end)
open(sys.argv[2], "w").write(doc[:a] + "\n" + head + rows + doc[b:])
PY
exit $status
