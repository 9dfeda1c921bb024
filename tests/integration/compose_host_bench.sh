#!/usr/bin/env bash
# Benchmark (not a ctest): the docker-compose topology's processes and flags (deploy/
# topology.env plus the docker test's short-run flags) run without containers, in one
# network namespace with the local profile (deploy/netns/run.sh --one-host --mode local:
# shared memory and loopback, as processes on one host), for SECONDS; prints the medians of
# the learner's RL rows as docker_test.sh prints them inside containers:
#   rl_rows=N updates_per_s=U env_steps_per_s=E
# Usage: compose_host_bench.sh --bin-dir DIR [--seconds S]   (root: a network namespace)
set -euo pipefail
bin_dir= seconds=60
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    --seconds) seconds=$2; shift 2 ;;
    *) echo "compose_host_bench: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n $bin_dir ]] || { echo "compose_host_bench: --bin-dir is required" >&2; exit 2; }
src=$(cd "$(dirname "$0")/../.." && pwd)
netns=$src/deploy/netns
run=$(head -c 64 /dev/urandom | tr -dc 'a-z0-9' | head -c 6)
work=$(mktemp -d "/tmp/col-compose-host-$run.XXXX")
trap '"$netns/down.sh" --run-id "$run" --grace 10 >/dev/null 2>&1; rm -rf "$work"' EXIT
source "$src/deploy/topology.env"
"$bin_dir/col-env" record --env "$COL_ENV" --expert heuristic --episodes 5 --seed 0 \
  --out "$work/demos.pb" > /dev/null
"$netns/up.sh" --run-id "$run" --hosts 3 --multicast on > /dev/null
# The docker test's flags (tests/integration/docker_test.sh) and the compose replay's
# --block-inserts (deploy/docker-compose.yml): 2 actors (hosts 1, 2) paced by insert credit,
# the evaluator every 200 updates on 2 episodes.
COL_LEARNER_EXTRA="--pretrain-steps 30 --env-steps 1000000000 --min-replay-size 200 --batch-size 64" \
COL_REPLAY_EXTRA="--min-size 200 --samples-per-insert 64 --block-inserts" \
COL_EVALUATOR_FLAGS="$(sed -e 's/--eval-every-updates 1000/--eval-every-updates 200/' \
  -e "s/--eval-episodes $COL_EVAL_EPISODES/--eval-episodes 2/" <<< "$COL_EVALUATOR_FLAGS")" \
  "$netns/run.sh" --run-id "$run" --mode local --one-host --bin-dir "$bin_dir" \
  --demos "$work/demos.pb" --out "$work/run" > /dev/null
sleep "$seconds"
awk -F, -f "$src/tests/integration/rl_rates.awk" "$work/run/metrics.csv"
