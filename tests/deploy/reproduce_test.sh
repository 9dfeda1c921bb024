#!/usr/bin/env bash
# deploy/reproduce.sh as a person uses it, on a tiny budget: the Table-1 grid (8 methods,
# one seed, real col-train runs), stopped with SIGINT once a run has its checkpoint, then
# the same command again: the stopped run resumes, the rest run, results.md has every
# row and the figure is drawn; a third time skips everything and changes nothing; a
# changed budget on the same folder is refused.
#
# Usage: reproduce_test.sh --bin-dir DIR
set -euo pipefail
bin=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin=$2; shift 2 ;;
    *) echo "unknown argument $1" >&2; exit 2 ;;
  esac
done
[[ -n "$bin" ]] || { echo "usage: $0 --bin-dir DIR" >&2; exit 2; }
src=${COL_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
out=$(mktemp -d /tmp/col-reproduce.XXXXXX)
pid=
cleanup() {
  local rc=$?
  [[ -n "$pid" ]] && kill -INT "$pid" 2>/dev/null && wait "$pid" 2>/dev/null
  if [[ $rc -eq 0 ]]; then rm -rf "$out"; else echo "reproduce_test: kept $out" >&2; fi
}
trap cleanup EXIT
fail() { echo "reproduce_test: FAIL: $*" >&2; exit 1; }

# Tiny budgets: CoL-PT keeps its own pretrain_steps (0), DDPG has none.
args=(table1 --seeds 0 --env-steps 3000 --jobs 2 --out "$out" --bin "$bin"
      --set col,col-per,col-bc,bc,bc-ddpg:pretrain_steps=200 --set eval_every=1000
      --set eval_episodes=1 --set checkpoint_every=1000
      --set dapg:dapg_trajectories_per_iteration=4 --set dapg:dapg_bc_epochs=1
      --status-seconds 2)

echo "== 1: start the grid, stop it with SIGINT once CoL has a checkpoint"
"$src/deploy/reproduce.sh" "${args[@]}" > "$out/first.log" 2>&1 &
pid=$!
for _ in $(seq 600); do
  [[ -f "$out/runs/dense/col-s0/checkpoints/learner.ckpt" ]] && break
  kill -0 "$pid" 2>/dev/null || break
  sleep 0.1
done
[[ -f "$out/runs/dense/col-s0/checkpoints/learner.ckpt" ]] || { cat "$out/first.log"; fail "no checkpoint"; }
kill -INT "$pid"
rc=0; wait "$pid" || rc=$?
pid=
cat "$out/first.log"
[[ $rc -eq 130 ]] || fail "a stopped grid exits 130, not $rc"
grep -q "stopping: every running col-train writes its checkpoint" "$out/first.log" || fail "no stop message"
grep -q "stopped CoL dense seed 0" "$out/first.log" || fail "CoL was not stopped mid-run"
[[ ! -f "$out/runs/dense/col-s0/reproduce.done" ]] || fail "a stopped run is marked done"
[[ -z "$(pgrep -f "$out/runs" || true)" ]] || fail "col-train still running after the stop"

echo "== 2: the same command again resumes the stopped run and finishes the grid"
"$src/deploy/reproduce.sh" "${args[@]}" > "$out/second.log" 2>&1 || { cat "$out/second.log"; fail "second run failed"; }
cat "$out/second.log"
grep -q "resumed CoL dense seed 0" "$out/second.log" || fail "CoL was not resumed"
grep -q "resumed from" "$out/runs/dense/col-s0/train.log" || fail "col-train did not resume"
for m in col col-pt col-per dapg ddpg bc bc-ddpg col-bc; do
  [[ -f "$out/runs/dense/$m-s0/reproduce.done" ]] || fail "$m not done"
done
results=$out/results.md
for m in 'CoL' 'CoL-PT' 'CoL+PER' 'DAPG' 'DDPG' 'BC' 'BC+DDPG' 'CoL-BC'; do
  line=$(grep -F "| $m | 1 of 1 | " "$results") || fail "no row for $m in results.md"
  # Table-1 average, after pre-training, last: numbers; the paper's value last
  echo "$line" | grep -Eq '^\| [^|]+ \| 1 of 1 \| -?[0-9]+\.[0-9] \+- [0-9.]+ \| -?[0-9.]+ \+- [0-9.]+ \| -?[0-9.]+ \+- [0-9.]+ \| [0-9.]+-[0-9.]+ \| -?[0-9.]+ \+- [0-9.]+ \|$' \
    || fail "row for $m is not numbers: $line"
done
grep -q "Table 1's ordering: here" "$results" || fail "no ordering claim"
[[ "$(head -c 8 "$out/figures/fig2-dense.png" | od -An -tx1 | tr -d ' \n')" == 89504e470d0a1a0a ]] \
  || fail "figures/fig2-dense.png is not a PNG"
grep -q "figures/fig2-dense.png" "$results" || fail "results.md does not show the figure"

echo "== 3: a third time skips every run and changes no run"
sums=$(cat "$out"/runs/dense/*/metrics.csv | md5sum)
"$src/deploy/reproduce.sh" "${args[@]}" > "$out/third.log" 2>&1 || { cat "$out/third.log"; fail "third run failed"; }
grep -q "8 runs: 8 finished before (skipped), 0 to run" "$out/third.log" || { cat "$out/third.log"; fail "not skipped"; }
[[ "$(cat "$out"/runs/dense/*/metrics.csv | md5sum)" == "$sums" ]] || fail "a finished run changed"

echo "== 4: another budget on the same folder is refused, naming the run"
rc=0
"$src/deploy/reproduce.sh" "${args[@]}" --env-steps 4000 > "$out/fourth.log" 2>&1 || rc=$?
cat "$out/fourth.log"
[[ $rc -ne 0 ]] || fail "a changed budget was accepted"
grep -q "was made by another command" "$out/fourth.log" || fail "no clear refusal"
echo "reproduce_test: OK"
