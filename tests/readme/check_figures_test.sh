#!/usr/bin/env bash
# check_figures.py itself: a quoted row that is in its source passes; a changed figure, a
# marker without a table and a missing source each fail, naming the line.
# Usage: check_figures_test.sh PYTHON SOURCE_DIR
set -uo pipefail
PY=$1 S=$2
W=$(mktemp -d /tmp/srmt_check_figures.XXXXXX)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$W/docs/results"
printf '| run | k |\n|---|---|\n| a | 3 of 3 |\n| b | 1 of 3 |\n' > "$W/docs/results/r.md"
doc() { printf '# t\n\n<!-- rows: docs/results/r.md -->\n| run | k |\n|---|---|\n%s\n' "$1" > "$W/doc.md"; }
check() { "$PY" "$S/tests/readme/check_figures.py" --repo "$W" --doc doc.md; }

doc "| b | 1 of 3 |"
out=$(check) || fail "a row of its source was refused: $out"
doc "| b | 2 of 3 |"
out=$(check) && fail "a changed figure passed: $out"
grep -q "doc.md:6: not in \`docs/results/r.md\`: | b | 2 of 3 |" <<< "$out" || fail "the changed row is not named: $out"
printf '<!-- rows: docs/results/r.md -->\n\ntext\n' > "$W/doc.md"
out=$(check) && fail "a marker without a table passed: $out"
grep -q "has no table below it" <<< "$out" || fail "no word of the missing table: $out"
printf '<!-- rows: docs/results/missing.md -->\n| a |\n|---|\n| 1 |\n' > "$W/doc.md"
out=$(check) && fail "a missing source passed: $out"
grep -q "missing.md" <<< "$out" || fail "the missing source is not named: $out"
echo "check_figures: 4 cases as expected"
