#!/usr/bin/env bash
# deploy/paper-runs.sh on a tiny budget: a sweep stopped (SIGTERM to its process group) in the
# middle of its second run resumes from that run's checkpoint and does not redo the first.
# Usage: resume_test.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
B=$1 S=$2
W=$(mktemp -d /tmp/srmt_paper_runs.XXXXXX)
pid=""
cleanup() {
  if [[ -n "$pid" ]]; then kill -KILL -- "-$pid" 2>/dev/null; fi
  rm -rf "$W"
}
trap cleanup EXIT
fail() { echo "FAIL: $*"; for f in "$W"/*.log; do echo "---- $f"; tail -20 "$f"; done; exit 1; }

budget=200000
args=(--no-build --build "$B" --out "$W/runs" --results "$W/results" --rewards sparse --cores "empty gru" --seeds 1
      --lengths "3 5" --eval-seeds 2
      --set "experiment.train_for_env_steps=$budget" --set experiment.save_every_sec=1
      --set sampling.batch_size=1024 --set sampling.num_batches_per_epoch=2
      --set sampling.num_workers=1 --set sampling.num_envs_per_worker=16)
first="$W/runs/sparse-empty-s42" second="$W/runs/sparse-gru-s42"

# 1. Start the sweep in its own process group; stop it once the second run has a checkpoint.
setsid "$S/deploy/paper-runs.sh" "${args[@]}" > "$W/first.log" 2>&1 &
pid=$!
for ((i = 0; i < 1800; i++)); do
  compgen -G "$second/checkpoints/ckpt-*/" > /dev/null && break
  kill -0 "$pid" 2>/dev/null || fail "the sweep ended before its second run checkpointed"
  sleep 0.1
done
compgen -G "$second/checkpoints/ckpt-*/" > /dev/null || fail "no checkpoint of the second run in 180 s"
kill -TERM -- "-$pid"
wait "$pid"
rc=$?
pid=""
[[ $rc -eq 130 ]] || fail "the stopped sweep exited $rc, expected 130"
grep -q "sparse/gru seed 42: stopped; run the same command again" "$W/first.log" ||
  fail "the stopped sweep did not say how to go on"
[[ -f "$first/eval.json" ]] || fail "the first run was not evaluated before the stop"
[[ ! -f "$second/eval.json" ]] || fail "the second run was evaluated although it was stopped"
stopped_at=$(sed -n 's/^ *"agent_steps": *\([0-9]*\).*/\1/p' "$second/summary.json")
[[ -n "$stopped_at" && $stopped_at -lt $budget ]] ||
  fail "the second run should have stopped short of $budget agent-steps (summary: ${stopped_at:-none})"
before=$(stat -c '%Y %s' "$first/eval.json" "$first/final.safetensors"; md5sum "$first/eval.json")

# 2. The same command again: the first run is skipped, the second resumes and is evaluated.
"$S/deploy/paper-runs.sh" "${args[@]}" > "$W/second.log" 2>&1 || fail "the resumed sweep failed"
grep -q "== sparse/empty seed 42: done before, skipped" "$W/second.log" || fail "first run not skipped"
grep -q "== sparse/gru seed 42: resuming the interrupted training" "$W/second.log" ||
  fail "second run not resumed"
grep -q "^resuming .*checkpoints/ckpt-" "$second/train.log" || fail "srmt_train did not resume"
after=$(stat -c '%Y %s' "$first/eval.json" "$first/final.safetensors"; md5sum "$first/eval.json")
[[ "$before" == "$after" ]] || fail "the finished first run was touched: $before -> $after"
trained=$(sed -n 's/^ *"agent_steps": *\([0-9]*\).*/\1/p' "$second/summary.json")
[[ $trained -ge $budget ]] || fail "the resumed run trained $trained < $budget agent-steps"
[[ -f "$second/eval.json" ]] || fail "the resumed run was not evaluated"
grep -Eq "^sparse/empty +1 " "$W/second.log" && grep -Eq "^sparse/gru +1 " "$W/second.log" ||
  fail "the summary table lacks a run"
for f in sparse-csr.svg sparse-isr.svg sparse-soc.svg summary.md summary.json; do
  [[ -s "$W/results/$f" ]] || fail "no $f"
done
for r in sparse-empty-s42 sparse-gru-s42; do
  for f in eval.json eval.csv summary.json config.yaml train-tail.log; do
    [[ -s "$W/results/runs/$r/$f" ]] || fail "no results/runs/$r/$f"
  done
done

# 3. Once more, with the run folders gone (a fresh checkout): the results count as done.
rm -rf "$W/runs"
"$S/deploy/paper-runs.sh" "${args[@]}" > "$W/third.log" 2>&1 || fail "the finished sweep failed"
[[ $(grep -c "done before, skipped" "$W/third.log") -eq 2 ]] || fail "a finished run was redone"
echo "PASS: stopped at $stopped_at agent-steps, resumed to $trained; the finished run untouched"
