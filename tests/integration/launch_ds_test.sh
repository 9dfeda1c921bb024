#!/usr/bin/env bash
# col-launch --discovery-server: col-launch starts fast-discovery-server, makes
# every process its client (profile discovery-server) and stops it at the end.
# Runs inside a network namespace of its own (only loopback, up), so the server's
# port and the DDS traffic cannot meet any other process on the machine, and so
# "no orphans" is exact: every process left in the namespace is one.
#   1. a short CoL run (2 actors, 1 evaluator) to the end of its budget: exit 0,
#      the server up on the address given, training and evaluation episodes in episodes.csv (which needs
#      discovery through the server: a CLIENT has no other way to find peers);
#      afterwards nothing is left in the namespace, the server included;
#   2. a second run: every child runs on the rendered discovery-server profile
#      (its command line); col-launch killed with SIGKILL mid-run: its children
#      (the server too) stop
#      by themselves (PR_SET_PDEATHSIG) and nothing is left in the namespace.
# Fails (never skips) without root, the binaries or fast-discovery-server.
# Usage: launch_ds_test.sh --bin-dir DIR
set -euo pipefail

bin_dir=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    *) echo "launch_ds_test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
fail() { echo "launch_ds_test FAIL: $*" >&2; exit 1; }
note() { echo "launch_ds_test $(date +%T) $*" >&2; }

[[ $(id -u) -eq 0 ]] || fail "needs root for a network namespace (CI runs as root)"
[[ -n $bin_dir ]] || fail "--bin-dir is required"
for b in col-launch col-replay col-learner col-actor col-env; do
  [[ -x $bin_dir/$b ]] || fail "$bin_dir/$b not built"
done
command -v fast-discovery-server >/dev/null || fail "fast-discovery-server missing (fastdds-tools)"
# shellcheck source=../../deploy/netns/lib.sh
source "$(cd "$(dirname "$0")/../.." && pwd)/deploy/netns/lib.sh"  # netns_end

run=$(head -c 64 /dev/urandom | tr -dc 'a-z0-9' | head -c 6)
ns=collaunch-$run
work=$(mktemp -d "/tmp/col-launch-ds-$run.XXXX")
ok=0
ns_pids() { ip netns pids "$ns" 2>/dev/null || true; }
cleanup() {
  set +e
  if ((ok == 0)); then
    keep=${COL_BINARY_DIR:-$work}/Testing/launch-ds
    rm -rf "$keep"
    mkdir -p "$keep"
    cp -r "$work"/run*/logs "$work"/*.log "$keep/" 2>/dev/null
    echo "launch_ds_test logs kept in $keep" >&2
  fi
  # Only processes inside this test's own namespace are signalled.
  netns_end "$ns" >/dev/null || echo "launch_ds_test FAIL: namespace $ns left" >&2
  rm -rf "$work"
}
trap cleanup EXIT

ip netns add "$ns"
ip -n "$ns" link set lo up
in_ns() { ip netns exec "$ns" "$@"; }

note "recording 3 heuristic demonstrations"
"$bin_dir/col-env" record --env lunar-lander-continuous --expert heuristic --episodes 3 --seed 0 \
  --out "$work/demos.pb" > "$work/col-env.log" 2>&1 || { cat "$work/col-env.log" >&2; fail "col-env record"; }

# A small CoL run: 30 pre-training updates, then 6,000 env steps of RL; one
# evaluation of 2 episodes every 250 env steps. --max-seconds only bounds a
# hung run (the budget normally ends it well before). The budget is not smaller
# on purpose: an episode can last 1,000 steps and two actors split a short budget
# unevenly (before the replay shared its credit among the connected actors, the
# first one took all of the first ~1,000 transitions), so a 1,000-step budget left
# one actor without a finished episode now and then.
launch_args=(--variant col --env lunar-lander-continuous --demos "$work/demos.pb" --seed 0
  --pretrain-steps 30 --min-replay-size 200 --batch-size 64 --eval-every 250
  --eval-episodes 2 --checkpoint-every 0 --actors 2 --evaluators 1 --no-plot
  --discovery-server 127.0.0.1:11811)
# Under ASan+UBSan (COL_SANITIZED=1) smaller networks, as in the other end-to-end tests.
[[ ${COL_SANITIZED:-0} == 1 ]] && launch_args+=(--actor-hidden 64 64 --critic-hidden 64 64)

# 1. To the end of the budget.
note "col-launch --discovery-server 127.0.0.1:11811, to the end of a 6,000-step budget"
rc=0
in_ns timeout -s INT 210 "$bin_dir/col-launch" "${launch_args[@]}" --env-steps 6000 \
  --max-seconds 200 --out "$work/run1" > "$work/launch1.log" 2>&1 || rc=$?
((rc == 0)) || { tail -30 "$work/launch1.log" >&2; fail "col-launch exited with $rc"; }
grep -q "learner finished its budget" "$work/launch1.log" ||
  fail "col-launch did not end at the learner's budget (see launch1.log)"
grep -q "profile discovery-server, 2 actors, 1 evaluators, Discovery Server 127.0.0.1:11811" \
  "$work/launch1.log" || fail "col-launch does not report the Discovery Server setup"
server_pid=$(sed -n 's/.*started discovery-server (pid \([0-9]*\)).*/\1/p' "$work/launch1.log" | head -1)
[[ -n $server_pid ]] || fail "col-launch did not start the discovery server"
grep -qF "UDPv4:[127.0.0.1]:11811" "$work/run1/logs/discovery-server.log" ||
  fail "the server does not listen on 127.0.0.1:11811: $(cat "$work/run1/logs/discovery-server.log")"
grep -q "discovery-server-process" "$work/run1/dds/discovery-server.xml" ||
  fail "no rendered discovery-server profile in the run folder"
note "ok: the server (pid $server_pid) listened on 127.0.0.1:11811"
episodes=$work/run1/episodes.csv
[[ -f $episodes ]] || fail "no episodes.csv"
count() { awk -F, -v id="$1" -v ev="$2" 'NR > 1 && $2 == id && $4 == ev { n++ } END { print n + 0 }' "$episodes"; }
for a in 0 1; do
  (($(count "$a" 0) >= 1)) || fail "no training episode of col-actor-$a in episodes.csv"
done
(($(count 1000 1) >= 2)) || fail "no complete evaluation (2 episodes of col-evaluator-0) in episodes.csv"
note "ok: episodes.csv has $(count 0 0) + $(count 1 0) training and $(count 1000 1) evaluation episodes"
left=$(ns_pids)
[[ -z $left ]] || fail "processes left after col-launch exited: $(ps -o pid,args -p "${left//$'\n'/,}" 2>/dev/null)"
kill -0 "$server_pid" 2>/dev/null && fail "the discovery server (pid $server_pid) outlived col-launch"
note "ok: nothing left, the server included"

# 2. col-launch killed outright: its children must not outlive it.
note "col-launch again, killed with SIGKILL once everything runs"
ip netns exec "$ns" "$bin_dir/col-launch" "${launch_args[@]}" --env-steps 10000000 --max-seconds 140 \
  --out "$work/run2" > "$work/launch2.log" 2>&1 &
launch_pid=$!
deadline=$((SECONDS + 60))
until grep -q "started col-evaluator-0" "$work/launch2.log" 2>/dev/null &&
    [[ $(ns_pids | wc -l) -ge 7 ]]; do
  ((SECONDS < deadline)) || fail "col-launch did not start its 7 processes within 60 s"
  kill -0 "$launch_pid" 2>/dev/null || fail "col-launch exited early: $(tail -5 "$work/launch2.log")"
  sleep 0.5
done
[[ $(ip netns identify "$launch_pid") == "$ns" ]] || fail "pid $launch_pid is not col-launch in $ns"
want="--dds-profile discovery-server --dds-profile-file $work/run2/dds/discovery-server.xml"
clients=0
for p in $(ns_pids); do
  cmd=$(tr '\0' ' ' < "/proc/$p/cmdline" 2>/dev/null) || continue
  case "$cmd" in
    */col-replay*|*/col-learner*|*/col-actor*)
      [[ $cmd == *"$want"* ]] || fail "not on the rendered discovery-server profile: $cmd"
      clients=$((clients + 1)) ;;
  esac
done
((clients == 5)) || fail "$clients col processes found, expected 5 (replay, learner, 2 actors, evaluator)"
note "ok: the 5 col processes run on the rendered discovery-server profile"
sleep 2
kill -KILL "$launch_pid"
wait "$launch_pid" 2>/dev/null || true
deadline=$((SECONDS + 40))
until [[ -z $(ns_pids) ]]; do
  ((SECONDS < deadline)) ||
    fail "40 s after SIGKILL to col-launch, still running: $(ps -o pid,args -p "$(ns_pids | paste -sd,)")"
  sleep 0.5
done
note "ok: after SIGKILL to col-launch its 6 children, the server included, stopped by themselves"
ok=1
note "PASS"
