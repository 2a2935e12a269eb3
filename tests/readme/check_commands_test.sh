#!/usr/bin/env bash
# check_commands.py itself: flags held in a bash array over several lines are checked against
# the program that gets them ("${CFG[@]}"), and so are the files the array names.
# Usage: check_commands_test.sh PYTHON SOURCE_DIR BUILD_DIR
set -uo pipefail
PY=$1 S=$2 B=$3
W=$(mktemp -d /tmp/srmt_check_commands.XXXXXX)
trap 'rm -rf "$W"' EXIT
fail() { echo "FAIL: $*"; exit 1; }
mkdir -p "$W/deploy/configs" && touch "$W/deploy/configs/ok.yaml"
doc() {
  printf '```sh\nB=build/release\nCFG=(--config %s\n     %s --domain 42)\n$B/learner/fleet/srmt_learner "${CFG[@]}" --run-dir runs/x &\n```\n' \
    "$1" "$2" > "$W/doc.md"
}
check() { "$PY" "$S/tests/readme/check_commands.py" --repo "$W" --build "$B" --doc doc.md; }

doc deploy/configs/ok.yaml --experiment
out=$(check) || fail "good flags in an array were refused: $out"
doc deploy/configs/ok.yaml --no-such-flag
out=$(check) && fail "an unknown flag in an array passed: $out"
grep -q "unknown flag --no-such-flag" <<< "$out" || fail "the flag is not named: $out"
doc deploy/configs/missing.yaml --experiment
out=$(check) && fail "a missing file in an array passed: $out"
grep -q "deploy/configs/missing.yaml does not exist" <<< "$out" || fail "the file is not named: $out"
echo "check_commands: 3 cases as expected"
