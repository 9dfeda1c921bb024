#!/usr/bin/env bash
# col across hosts on one machine: a short CoL run on LunarLander over the
# deploy/netns topology (host 0: col-replay + col-learner [+ Discovery Server],
# hosts 1 and 2: one col-actor each, host 1 also the evaluator), with multicast discovery (--mode lan) or
# with multicast dropped by the bridge and a Discovery Server (--mode ds).
# Asserts, from a netns_monitor in host 0 (the replay's host):
#   1. chunks of transitions from every actor host reach host 0, and the
#      replay's insert count grows with nothing rejected;
#   2. weights reach every actor host (its stats: weights received, version >= 1),
#      and the evaluator's evaluation episodes, like both actors' training
#      episodes, reach the learner's episodes.csv across the bridge;
#   3. host 2 cut off the bridge for longer than the DDS lease: nothing from it
#      arrives, the learner and the replay keep going on host 1's data;
#   4. host 2 plugged back in: its actor rejoins, its chunks arrive again and it
#      acts with weights at least as new as those published when it came back.
# Fails (never skips) without root, the binaries or fast-discovery-server.
# Cleans up everything it made (namespaces, processes, state), also on failure;
# the logs of a failed run are kept in $COL_BINARY_DIR/Testing/netns-MODE.
#
# Usage: netns_test.sh --mode lan|ds --bin-dir DIR
set -euo pipefail

mode=
bin_dir=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --mode) mode=$2; shift 2 ;;
    --bin-dir) bin_dir=$2; shift 2 ;;
    *) echo "netns_test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done

src=${COL_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
netns=$src/deploy/netns
fail() { echo "netns_test[$mode] FAIL: $*" >&2; exit 1; }
note() { echo "netns_test[$mode] $(date +%T) $*" >&2; }

[[ $mode == lan || $mode == ds ]] || fail "--mode must be lan or ds"
[[ $(id -u) -eq 0 ]] || fail "needs root for network namespaces (CI runs as root)"
[[ -n $bin_dir ]] || fail "--bin-dir is required"
for b in col-replay col-learner col-actor col-env netns_monitor; do
  [[ -x $bin_dir/$b ]] || fail "$bin_dir/$b not built"
done
if [[ $mode == ds ]]; then
  command -v fast-discovery-server >/dev/null || fail "fast-discovery-server missing (fastdds-tools)"
fi
source "$src/deploy/topology.env"

# Under ASan+UBSan (COL_SANITIZED=1, set by ctest in the asan preset) every wait
# gets twice as long; the assertions stay the same.
slow=1
[[ ${COL_SANITIZED:-0} == 1 ]] && slow=2
test_deadline=$((SECONDS + 190 * slow))
run=$(head -c 64 /dev/urandom | tr -dc 'a-z0-9' | head -c 6)
work=$(mktemp -d "/tmp/col-netns-test-$run.XXXX")
state=/tmp/col-netns-$run
ok=0
cleanup() {
  set +e
  if ((ok == 0)) && [[ -d $state ]]; then
    keep=${COL_BINARY_DIR:-$work}/Testing/netns-$mode
    rm -rf "$keep"
    mkdir -p "$keep"
    cp -r "$state/logs" "$keep/" 2>/dev/null
    echo "netns_test[$mode] logs kept in $keep" >&2
  fi
  "$netns/down.sh" --run-id "$run" --grace 10 >&2
  local left
  left=$(ip netns list | grep -c -- "-$run\b")
  ((left == 0)) || echo "netns_test[$mode] FAIL: $left namespaces of run $run left" >&2
  rm -rf "$work"
}
trap cleanup EXIT

note "recording 3 heuristic demonstrations"
"$bin_dir/col-env" record --env "$COL_ENV" --expert heuristic --episodes 3 --seed 0 \
  --out "$work/demos.pb" > "$work/col-env.log" 2>&1 || { cat "$work/col-env.log" >&2; fail "col-env record"; }

multicast=on
[[ $mode == ds ]] && multicast=off
"$netns/up.sh" --run-id "$run" --hosts 3 --multicast "$multicast" > /dev/null
profile=$COL_LAN_PROFILE
[[ $mode == ds ]] && profile=$COL_DS_PROFILE

if [[ $mode == ds ]]; then
  # The bridge really drops multicast: two lan-profile monitors never meet.
  lan=$COL_LAN_PROFILE
  "$netns/run.sh" --run-id "$run" --mode lan exec 1 probe-1 -- "$bin_dir/netns_monitor" \
    --no-transitions --announce probe-1 --seconds 4 --dds-domain "$COL_DDS_DOMAIN" \
    --dds-profile "$lan" --dds-profile-file "$state/host1/$lan.xml"
  ip netns exec "colhost0-$run" "$bin_dir/netns_monitor" --no-transitions --seconds 4 \
    --dds-domain "$COL_DDS_DOMAIN" --dds-profile "$lan" \
    --dds-profile-file "$state/host0/$lan.xml" > "$work/probe.log" 2>&1
  grep -q "source=probe-1" "$work/probe.log" &&
    fail "multicast discovery crossed the bridge although up.sh --multicast off should drop it"
  # ...while the announcing probe did run (it reads its own announcements).
  grep -q "source=probe-1" "$state/logs/probe-1.log" || fail "the multicast probe on host 1 did not run"
  note "ok: multicast discovery does not cross the bridge"
fi

# The monitor is started first so that it sees every process from the start;
# its DDS flags are exactly the ones run.sh gives the replay's host.
monitor_log=$state/logs/monitor.log
"$netns/run.sh" --run-id "$run" --mode "$mode" exec 0 monitor -- "$bin_dir/netns_monitor" \
  --dds-domain "$COL_DDS_DOMAIN" --dds-profile "$profile" \
  --dds-profile-file "$state/host0/$profile.xml"
# A short CoL run that never reaches its budget while the test watches; stats
# twice a second where a binary has the flag.
has_flag() {
  local help
  help=$("$bin_dir/$1" ${2:+"$2"} --help 2>&1 || true)
  [[ $help == *"$3"* ]]
}
fast_stats() { if has_flag "$@" --stats-seconds; then echo "--stats-seconds 0.5"; fi; }
COL_LEARNER_EXTRA="--pretrain-steps 30 --env-steps 10000000 --min-replay-size 200 --batch-size 64 $(fast_stats col-learner "")" \
COL_ACTOR_EXTRA="$(fast_stats col-actor "")" \
COL_EVALUATOR_EXTRA="$(fast_stats col-actor "")" \
COL_REPLAY_EXTRA="--min-size 200 --samples-per-insert 64 $(fast_stats col-replay serve)" \
  "$netns/run.sh" --run-id "$run" --mode "$mode" --bin-dir "$bin_dir" --demos "$work/demos.pb" \
  --out "$work/run"

now() { date +%s.%N; }
# last FIELD of monitor lines matching PATTERN with t >= SINCE (empty if none).
last() {
  awk -v pat="$1" -v f="$2" -v since="${3:-0}" '
    $0 ~ pat { t = substr($1, 3) + 0; if (t < since) next;
               for (i = 2; i <= NF; i++) { split($i, kv, "="); if (kv[1] == f) v = kv[2] } }
    END { print v }' "$monitor_log"
}
# wait_for SECONDS DESCRIPTION COMMAND...: polls COMMAND until it succeeds. No
# wait runs past the test's own deadline, well inside ctest's timeout (240 s; 480 s under ASan)
# (a ctest timeout kills the script before its cleanup trap can run).
wait_for() {
  local limit=$1 what=$2
  shift 2
  local deadline=$((SECONDS + limit * slow))
  ((deadline <= test_deadline)) || deadline=$test_deadline
  until "$@"; do
    ((SECONDS < deadline)) || fail "after ${limit}s: $what"
    sleep 0.5
  done
  note "ok: $what"
}
alive() {
  local name
  for name in "$@"; do
    kill -0 "$(cat "$state/pids/$name.pid")" 2>/dev/null || fail "$name died (see logs/$name.log)"
  done
}
ge() { [[ -n $1 ]] && awk -v a="$1" -v b="$2" 'BEGIN { exit !(a + 0 >= b + 0) }'; }

chunks_from() { ge "$(last "chunks actor=$1 " chunks "${2:-0}")" "${3:-1}"; }
weights_at() { ge "$(last "stats actor id=$1 " policy_version "${2:-0}")" "${3:-1}"; }
replay_inserts_ge() { ge "$(last "stats replay " inserts_total)" "$1"; }
learner_step_ge() { ge "$(last "stats learner " step)" "$1"; }

# 1 and 2: every actor host's transitions reach host 0, weights reach every host.
for a in 1 2; do
  wait_for 90 "transitions of col-actor-$a (host $a) reach host 0" chunks_from "$a"
done
for a in 1 2; do
  wait_for 60 "weights reach col-actor-$a (host $a)" weights_at "$a"
done
wait_for 30 "col-replay accepts transitions" replay_inserts_ge 1
rejected=$(last "stats replay " rejected)
[[ ${rejected:-0} == 0 ]] || fail "col-replay rejected $rejected transitions"
# episodes.csv: wall_time,actor_id,episode_id,evaluation,... (learner/train/metrics.cc).
episodes_ge() {  # episodes_ge ACTOR_ID EVALUATION N: that many rows in episodes.csv
  [[ -f $work/run/episodes.csv ]] || return 1
  local n
  n=$(awk -F, -v id="$1" -v ev="$2" 'NR > 1 && $2 == id && $4 == ev { n++ } END { print n + 0 }' \
    "$work/run/episodes.csv")
  ((n >= $3))
}
wait_for 90 "evaluation episodes of col-evaluator (host 1) reach the learner's episodes.csv" \
  episodes_ge 1000 1 1
for a in 1 2; do
  wait_for 30 "training episodes of col-actor-$a (host $a) reach the learner's episodes.csv" \
    episodes_ge "$a" 0 1
done
alive col-replay col-learner col-actor-1 col-actor-2 col-evaluator

# 3: cut host 2 off for longer than the 10 s lease.
chunks2_before=$(last "chunks actor=2 " chunks)
step_before=$(last "stats learner " step)
inserts_before=$(last "stats replay " inserts_total)
"$netns/link-down.sh" --run-id "$run" 2
t_down=$(now)
sleep 13
t_cut_end=$(now)
heard=$(awk -v a="$t_down" -v b="$t_cut_end" '
  /stats actor id=2 |chunks actor=2 / { t = substr($1, 3) + 0; if (t > a + 1.5 && t < b) n++ }
  END { print n + 0 }' "$monitor_log")
((heard == 0)) || fail "host 2 was cut off but $heard of its messages reached host 0"
wait_for 20 "col-learner keeps updating while host 2 is cut off" learner_step_ge $((step_before + 1))
wait_for 20 "col-replay keeps inserting host 1's transitions" replay_inserts_ge $((inserts_before + 1))
note "during the cut: learner step $step_before -> $(last "stats learner " step)," \
  "replay inserts $inserts_before -> $(last "stats replay " inserts_total)"

# 4: plug it back in: the actor rejoins and gets the current weights.
version_at_up=$(last "stats learner " weights_version)
"$netns/link-up.sh" --run-id "$run" 2
t_up=$(now)
wait_for 45 "col-actor-2 rejoins: its chunks reach host 0 again" \
  chunks_from 2 "$t_up" $((chunks2_before + 1))
wait_for 45 "col-actor-2 acts with weights >= version $version_at_up (published at link-up)" \
  weights_at 2 "$t_up" "$version_at_up"
alive col-replay col-learner col-actor-1 col-actor-2 col-evaluator
[[ $mode == ds ]] && alive discovery-server
rejoin_s=$(awk -v up="$t_up" '/chunks actor=2 / { t = substr($1, 3) + 0;
  if (t >= up) { printf "%.1f", t - up; exit } }' "$monitor_log")
note "host 2 rejoined: first chunk ${rejoin_s}s after link-up; acting version" \
  "$(last "stats actor id=2 " policy_version) (learner published $version_at_up at link-up)"
note "evaluation episodes in episodes.csv: $(awk -F, 'NR > 1 && $4 == 1 { n++ } END { print n + 0 }' \
  "$work/run/episodes.csv")"
note "measured: replay inserts/s $(last "stats replay " inserts_per_s)," \
  "weights publish-to-use p50 ms: host 1 $(last "stats actor id=1 " weights_latency_p50_ms)," \
  "host 2 $(last "stats actor id=2 " weights_latency_p50_ms)"
ok=1
note "PASS"
