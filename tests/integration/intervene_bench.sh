#!/usr/bin/env bash
# Benchmark (not a ctest): a pilot's input latency on one host. A col-launch run
# (2 actors, 1 evaluator) on a private DDS domain; col-pilot intervene takes over
# actor 0 with the scripted stand-in for --hold-steps steps (50 steps/s: 1500 is
# 30 s) and prints the send-to-apply latency of its actions (PilotCommand
# send_time_ns to the actor's env step with it, both Unix ns on this host), as
# the actor echoes them on col/actor_live; the actor logs its own count.
# Prints the pilot's summary lines and the actor's.
# Usage: intervene_bench.sh --bin-dir DIR [--hold-steps N] [--domain D] [--out DIR]
set -euo pipefail

bin_dir= hold=1500 domain=$((150 + $$ % 50)) out=/tmp/col-intervene-bench
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    --hold-steps) hold=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    *) echo "intervene_bench: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n $bin_dir ]] || { echo "intervene_bench: --bin-dir is required" >&2; exit 2; }
src=$(cd "$(dirname "$0")/../.." && pwd)
rm -rf "$out" && mkdir -p "$out"
"$bin_dir/col-env" record --env lunar-lander-continuous --episodes 3 --out "$out/demos.pb" >/dev/null
export COL_DDS_DOMAIN=$domain
"$bin_dir/col-launch" --config "$src/deploy/configs/col-lunar-dense.toml" --demos "$out/demos.pb" \
  --out "$out/run" --pretrain-steps 400 --env-steps 100000000 --eval-every 1000000 \
  --actors 2 --evaluators 1 --dds-domain "$domain" --no-plot > "$out/launch.log" 2>&1 &
launch=$!
trap 'kill -TERM $launch 2>/dev/null || true; wait $launch 2>/dev/null || true' EXIT
"$bin_dir/col-pilot" intervene --actor 0 --dds-domain "$domain" --take-after-steps 50 \
  --hold-steps "$hold" --watch-after-steps 20 --wait-seconds 120 > "$out/pilot.log" 2>&1
kill -TERM $launch
wait $launch || true
trap - EXIT
grep -h "drove\|latency over" "$out/pilot.log"
grep -h "pilot actions applied" "$out/run/logs/col-actor-0.log"
