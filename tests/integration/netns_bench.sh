#!/usr/bin/env bash
# Benchmark (not a ctest): a CoL run on the deploy/netns topology with N actor
# hosts, or with every actor in host 0 (--one-host, the same UDP profile without
# the bridge), measured by a netns_monitor in host 0 over the second half of the
# run. Prints one line:
#   mode=M actors=N one_host=0|1 inserts_per_s=X updates_per_s=Y env_steps_per_s=Z weights_p50_ms=W
# (means over the window of what col-replay, col-learner and the actors report;
# weights_p50_ms is the median over actors of their publish-to-use p50.)
# Usage: netns_bench.sh --bin-dir DIR [--mode lan|ds] [--actors N] [--one-host] [--seconds S]
set -euo pipefail

bin_dir=
mode=lan
actors=2
one_host=
seconds=30
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --actors) actors=$2; shift 2 ;;
    --one-host) one_host=--one-host; shift ;;
    --seconds) seconds=$2; shift 2 ;;
    *) echo "netns_bench: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n $bin_dir ]] || { echo "netns_bench: --bin-dir is required" >&2; exit 2; }
src=$(cd "$(dirname "$0")/../.." && pwd)
netns=$src/deploy/netns
source "$src/deploy/topology.env"

run=$(head -c 64 /dev/urandom | tr -dc 'a-z0-9' | head -c 6)
work=$(mktemp -d)
state=/tmp/col-netns-$run
trap '"$netns/down.sh" --run-id "$run" >/dev/null 2>&1; rm -rf "$work"' EXIT

"$bin_dir/col-env" record --env "$COL_ENV" --expert heuristic --episodes 3 --seed 0 \
  --out "$work/demos.pb" > /dev/null 2>&1
multicast=on
profile=$COL_LAN_PROFILE
if [[ $mode == ds ]]; then
  multicast=off
  profile=$COL_DS_PROFILE
fi
"$netns/up.sh" --run-id "$run" --hosts $((actors + 1)) --multicast "$multicast" > /dev/null 2>&1
"$netns/run.sh" --run-id "$run" --mode "$mode" exec 0 monitor -- "$bin_dir/netns_monitor" \
  --dds-domain "$COL_DDS_DOMAIN" --dds-profile "$profile" \
  --dds-profile-file "$state/host0/$profile.xml" 2>/dev/null
COL_LEARNER_EXTRA="--pretrain-steps 30 --env-steps 100000000 --min-replay-size 200 --batch-size 64 --stats-seconds 1" \
COL_ACTOR_EXTRA="--stats-seconds 1" \
COL_REPLAY_EXTRA="--min-size 200 --samples-per-insert 64 --stats-seconds 1" \
  "$netns/run.sh" --run-id "$run" --mode "$mode" --bin-dir "$bin_dir" --demos "$work/demos.pb" \
  --out "$work/run" $one_host 2>/dev/null
start=$(date +%s)
sleep "$seconds"
awk -v from=$((start + seconds / 2)) -v mode="$mode" -v n="$actors" -v one="${one_host:+1}" '
  function field(name,   i, kv) { for (i = 2; i <= NF; i++) { split($i, kv, "="); if (kv[1] == name) return kv[2] + 0 } }
  { t = substr($1, 3) + 0; if (t < from) next }
  / stats replay / { ins += field("inserts_per_s"); ni++ }
  / stats learner / { upd += field("updates_per_s"); nu++ }
  / stats actor / { id = field("id"); steps[id] += field("env_steps_per_s"); ns[id]++; lat[id] = field("weights_latency_p50_ms") }
  END {
    total = 0; k = 0
    for (id in steps) { total += steps[id] / ns[id]; v[++k] = lat[id] }
    for (i = 2; i <= k; i++) for (j = i; j > 1 && v[j - 1] > v[j]; j--) { x = v[j]; v[j] = v[j - 1]; v[j - 1] = x }
    med = k ? (k % 2 ? v[(k + 1) / 2] : (v[k / 2] + v[k / 2 + 1]) / 2) : 0
    printf "mode=%s actors=%d one_host=%d inserts_per_s=%.0f updates_per_s=%.0f env_steps_per_s=%.0f weights_p50_ms=%.2f\n",
      mode, n, one + 0, ni ? ins / ni : 0, nu ? upd / nu : 0, total, med
  }' "$state/logs/monitor.log"
