#!/usr/bin/env bash
# Benchmark (not a ctest): a CoL run on the deploy/netns topology with N actor
# hosts, or with every actor in host 0 (--one-host), measured by a netns_monitor
# in host 0 over the second half of each run. Root only (network namespaces).
#   --mode lan     profile lan (UDP only) - across the bridge, or in host 0 with --one-host
#   --mode ds      profile discovery-server (multicast dropped, a Discovery Server in host 0)
#   --mode local   profile local (loopback + shared memory, what one machine uses by
#                  default); implies --one-host
# No evaluator runs, the monitor reads no transitions (it would double what host 0
# receives), actors are not held back by the replay (no --block-inserts, as in the
# netns test), so the figures are what the actors can push and the learner can pull.
# Prints one line per run and, with --runs > 1, the medians:
#   mode=M actors=N one_host=0|1 run=K actors_seen=N inserts_per_s=X updates_per_s=Y env_steps_per_s=Z weights_p50_ms=A weights_p90_ms=B
# Rates are differences of the processes' own counters over the window: inserts_per_s
# from col-replay's inserts_total (transitions reaching the replay), updates_per_s
# from col-learner's step, env_steps_per_s from each actor's env_steps, summed over
# the actors_seen actors that reported in the window;
# weights_p50/p90_ms: percentiles of the publish-to-use latency of the newest
# snapshot (learner publish_time to the actor's swap-in), sampled from every
# actor's stats twice a second over the window.
# Usage: netns_bench.sh --bin-dir DIR [--mode lan|ds|local] [--actors N] [--one-host]
#                       [--seconds S] [--runs K] [--domain D] [--keep DIR]
#   --keep DIR  copy each run's monitor log to DIR
set -euo pipefail

bin_dir=
mode=lan
actors=2
one_host=
seconds=30
runs=1
domain=197
keep=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --actors) actors=$2; shift 2 ;;
    --one-host) one_host=--one-host; shift ;;
    --seconds) seconds=$2; shift 2 ;;
    --runs) runs=$2; shift 2 ;;
    --domain) domain=$2; shift 2 ;;
    --keep) keep=$2; shift 2 ;;
    *) echo "netns_bench: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n $bin_dir ]] || { echo "netns_bench: --bin-dir is required" >&2; exit 2; }
[[ $(id -u) -eq 0 ]] || { echo "netns_bench: must run as root (network namespaces)" >&2; exit 2; }
src=$(cd "$(dirname "$0")/../.." && pwd)
netns=$src/deploy/netns
source "$src/deploy/topology.env"

multicast=on
case "$mode" in
  lan) profile=$COL_LAN_PROFILE ;;
  ds) profile=$COL_DS_PROFILE; multicast=off ;;
  local) profile=local; one_host=--one-host ;;
  *) echo "netns_bench: --mode lan, ds or local" >&2; exit 2 ;;
esac

run=
work=$(mktemp -d)
cleanup() {
  [[ -z $run ]] || "$netns/down.sh" --run-id "$run" >/dev/null 2>&1 || true
  rm -rf "$work"
}
trap cleanup EXIT
"$bin_dir/col-env" record --env "$COL_ENV" --expert heuristic --episodes 3 --seed 0 \
  --out "$work/demos.pb" > /dev/null 2>&1

one_run() {  # one_run K: prints the result line of run K
  run=$(head -c 64 /dev/urandom | tr -dc 'a-z0-9' | head -c 6)
  local state=/tmp/col-netns-$run file
  "$netns/up.sh" --run-id "$run" --hosts $((actors + 1)) --multicast "$multicast" > /dev/null 2>&1
  file=$state/host0/$profile.xml
  [[ $mode == local ]] && file=$src/deploy/fastdds/local.xml
  "$netns/run.sh" --run-id "$run" --mode "$mode" exec 0 monitor -- "$bin_dir/netns_monitor" \
    --no-transitions --dds-domain "$domain" --dds-profile "$profile" --dds-profile-file "$file" \
    2>/dev/null
  COL_LEARNER_EXTRA="--pretrain-steps 30 --env-steps 100000000 --min-replay-size 200 --batch-size 64 --stats-seconds 1" \
  COL_ACTOR_EXTRA="--stats-seconds 0.5" \
  COL_REPLAY_EXTRA="--min-size 200 --samples-per-insert 64 --stats-seconds 1" \
    "$netns/run.sh" --run-id "$run" --mode "$mode" --domain "$domain" --bin-dir "$bin_dir" \
    --demos "$work/demos.pb" --out "$work/run-$1" --no-evaluator $one_host 2>/dev/null
  local start
  start=$(date +%s)
  sleep "$seconds"
  cp "$state/logs/monitor.log" "$work/monitor-$1.log"
  if [[ -n $keep ]]; then
    mkdir -p "$keep"
    cp "$state/logs/monitor.log" "$keep/monitor-$mode-$actors${one_host:+-one-host}-$(date +%H%M%S).log"
  fi
  "$netns/down.sh" --run-id "$run" >/dev/null 2>&1 || true
  run=
  awk -v from=$((start + seconds / 2)) -v mode="$mode" -v n="$actors" -v one="${one_host:+1}" -v k="$1" '
    function field(name,   i, kv) { for (i = 2; i <= NF; i++) { split($i, kv, "="); if (kv[1] == name) return kv[2] + 0 } }
    function pct(p) { return m ? lat[int((m - 1) * p + 0.5) + 1] : 0 }
    function rate(key, t, v) { if (!(key in t0)) { t0[key] = t; v0[key] = v } t1[key] = t; v1[key] = v }
    function per_s(key) { return (key in t0 && t1[key] > t0[key]) ? (v1[key] - v0[key]) / (t1[key] - t0[key]) : 0 }
    { t = substr($1, 3) + 0; if (t < from) next }
    / stats replay / { rate("replay", t, field("inserts_total")) }
    / stats learner / { rate("learner", t, field("step")) }
    / stats actor / && field("evaluator") == 0 {
      id = field("id"); seen[id] = 1; rate("actor" id, t, field("env_steps"))
      if (field("weights_received") > 0) lat[++m] = field("weights_latency_ms") }
    END {
      total = 0; na = 0
      for (id in seen) { total += per_s("actor" id); na++ }
      for (i = 2; i <= m; i++) for (j = i; j > 1 && lat[j - 1] > lat[j]; j--) { x = lat[j]; lat[j] = lat[j - 1]; lat[j - 1] = x }
      printf "mode=%s actors=%d one_host=%d run=%d actors_seen=%d inserts_per_s=%.0f updates_per_s=%.0f env_steps_per_s=%.0f weights_p50_ms=%.2f weights_p90_ms=%.2f\n",
        mode, n, one + 0, k, na, per_s("replay"), per_s("learner"), total, pct(0.5), pct(0.9)
    }' "$work/monitor-$1.log"
}

for ((k = 1; k <= runs; k++)); do one_run "$k" | tee -a "$work/results"; done
if ((runs > 1)); then
  awk '
    { for (i = 1; i <= NF; i++) { split($i, kv, "="); key[i] = kv[1]; v[i, NR] = kv[2] } nf = NF }
    END {
      line = ""
      for (i = 1; i <= nf; i++) {
        if (key[i] == "run") { line = line " run=median"; continue }
        if (key[i] == "mode" || key[i] == "actors" || key[i] == "one_host" || key[i] == "actors_seen") { line = line " " key[i] "=" v[i, 1]; continue }
        for (r = 1; r <= NR; r++) a[r] = v[i, r] + 0
        for (r = 2; r <= NR; r++) for (j = r; j > 1 && a[j - 1] > a[j]; j--) { x = a[j]; a[j] = a[j - 1]; a[j - 1] = x }
        med = NR % 2 ? a[(NR + 1) / 2] : (a[NR / 2] + a[NR / 2 + 1]) / 2
        line = line " " key[i] "=" med
      }
      print substr(line, 2)
    }' "$work/results"
fi
