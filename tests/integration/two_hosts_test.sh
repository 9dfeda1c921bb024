#!/usr/bin/env bash
# docs/deploy.md's "Two real hosts, step by step", run as written on two emulated
# hosts: network namespaces A and B, each with only lo and an eth0 (the two ends
# of one veth pair, addresses from a private /24 that exists only inside them).
# The commands are the code blocks of docs/deploy.md marked
# <!-- two-hosts: NAME --> (demos, ds-A, ds-B, lan-A, lan-B), with only these
# replacements: the guide's addresses 10.0.0.5 / 10.0.0.6 by A's and B's, the
# relative paths build/release/bin/ and deploy/ by this build's and checkout's,
# /tmp/ by a per-host folder; a short budget is appended to A's col-launch line.
# Each host runs in a folder of its own (its working directory).
#
# For --mode ds (4a) and --mode lan (4b), what step 5 of the guide lists:
#   - A's col-launch ends at the learner's budget (exit 0), and B's actors then
#     stop by themselves (step 6: CONTROL_SHUTDOWN reaches every host);
#   - transitions of both of B's actors (101, 102) reach A: a netns_monitor in A
#     sees their chunks on col/transitions;
#   - weights reach B: both actors report weights_received > 0, and their
#     training episodes land in A's episodes.csv, next to A's actor 0 and the
#     evaluator 1000;
#   - the probe of step 5 (netns_monitor --no-transitions in B) sees A's replay
#     and learner stats;
#   - nothing is left running in either namespace afterwards.
# Fails (never skips) without root, the binaries or the marked blocks.
# Usage: two_hosts_test.sh --bin-dir DIR --mode ds|lan
set -euo pipefail

bin_dir=
mode=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    *) echo "two_hosts_test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
fail() { echo "two_hosts_test FAIL: $*" >&2; exit 1; }
note() { echo "two_hosts_test $(date +%T) $*" >&2; }

[[ $(id -u) -eq 0 ]] || fail "needs root for network namespaces (CI runs as root)"
[[ -n $bin_dir ]] || fail "--bin-dir is required"
[[ $mode == ds || $mode == lan ]] || fail "--mode ds or lan"
bin_dir=$(cd "$bin_dir" && pwd)
src=$(cd "$(dirname "$0")/../.." && pwd)
guide=$src/docs/deploy.md
for b in col-launch col-replay col-learner col-actor col-env netns_monitor; do
  [[ -x $bin_dir/$b ]] || fail "$bin_dir/$b not built"
done
command -v fast-discovery-server >/dev/null || fail "fast-discovery-server missing (fastdds-tools)"
# shellcheck source=../../deploy/netns/lib.sh
source "$src/deploy/netns/lib.sh"  # netns_end

# The code block after the marker line <!-- two-hosts: NAME -->.
block() {
  local text
  text=$(awk -v m="<!-- two-hosts: $1 -->" '
    $0 == m { armed = 1; next }
    armed && /^```/ { if (inside) exit; inside = 1; next }
    inside { print }' "$guide")
  [[ -n $text ]] || fail "no code block marked '<!-- two-hosts: $1 -->' in docs/deploy.md"
  printf '%s\n' "$text"
}

run=$(head -c 64 /dev/urandom | tr -dc 'a-z0-9' | head -c 6)
ns_a=colguideA-$run
ns_b=colguideB-$run
# A private /24 of the test's own, different from deploy/topology.env's netns subnet.
a_addr=10.77.9.5
b_addr=10.77.9.6
work=$(mktemp -d "/tmp/col-two-hosts-$run.XXXX")
ok=0
ns_pids() { ip netns pids "$1" 2>/dev/null || true; }
cleanup() {
  set +e
  if ((ok == 0)); then
    keep=${COL_BINARY_DIR:-$work}/Testing/two-hosts-$mode
    rm -rf "$keep"
    mkdir -p "$keep"
    for h in A B; do
      mkdir -p "$keep/$h"
      cp "$work/$h"/*.log "$keep/$h/" 2>/dev/null
      cp -r "$work/$h/runs/two-hosts/logs" "$keep/$h/" 2>/dev/null
    done
    echo "two_hosts_test logs kept in $keep" >&2
  fi
  # Only processes inside this test's own namespaces are signalled.
  local ns
  for ns in $(netns_end "$ns_a" "$ns_b"); do echo "two_hosts_test FAIL: namespace $ns left" >&2; done
  rm -rf "$work"
}
trap cleanup EXIT

# Two hosts on one link: each namespace gets one end of a veth pair as eth0.
ip netns add "$ns_a"
ip netns add "$ns_b"
ip link add "cga$run" netns "$ns_a" type veth peer name "cgb$run" netns "$ns_b"
ip -n "$ns_a" link set "cga$run" name eth0
ip -n "$ns_b" link set "cgb$run" name eth0
ip -n "$ns_a" addr add "$a_addr/24" dev eth0
ip -n "$ns_b" addr add "$b_addr/24" dev eth0
for ns in "$ns_a" "$ns_b"; do
  ip -n "$ns" link set lo up
  ip -n "$ns" link set eth0 up
  ip -n "$ns" link set eth0 multicast on
done

# A guide block as host H runs it: addresses, paths and /tmp replaced.
render() {  # render H TEXT
  local h=$1 text=$2
  text=${text//10.0.0.5/$a_addr}
  text=${text//10.0.0.6/$b_addr}
  # /tmp/ first: the build's and the checkout's paths may themselves lie under /tmp.
  text=${text//\/tmp\//$work/$h/tmp/}
  text=${text//build\/release\/bin\//$bin_dir/}
  # deploy/ at the start of a word (not inside a path like .../deploy/...).
  text=$(printf '%s\n' "$text" | sed -E "s#(^|[[:space:]])deploy/#\\1$src/deploy/#g")
  printf '%s\n' "$text"
}
on_host() {  # on_host H COMMANDS...: bash in host H's namespace and folder
  local h=$1 ns
  shift
  [[ $h == A ]] && ns=$ns_a || ns=$ns_b
  (cd "$work/$h" && ip netns exec "$ns" bash -euo pipefail -c "$*")
}
mkdir -p "$work/A/tmp" "$work/B/tmp"

section=4$([[ $mode == ds ]] && echo a || echo b)
note "host A $a_addr ($ns_a), host B $b_addr ($ns_b), guide section $section"
note "A: step 3, the demonstrations"
on_host A "$(render A "$(block demos)")" > "$work/A/col-env.log" 2>&1 ||
  { cat "$work/A/col-env.log" >&2; fail "step 3 (demos block) failed on A"; }

# B first: its actors wait for weights and a replay (step 5's waiting lines),
# so every one of them is up when the run starts, and the budget cannot end
# before they joined.
note "B: step $section, two actors (101, 102)"
on_host B "$(render B "$(block "$mode-B")")" > "$work/B/block.log" 2>&1 ||
  { cat "$work/B/block.log" >&2; fail "the $mode-B block failed on B"; }
profile_b=$work/B/tmp/$([[ $mode == ds ]] && echo ds.xml || echo lan.xml)
[[ -s $profile_b ]] || fail "the $mode-B block rendered no $profile_b"

# The probes: B's is step 5's; A's also reads col/transitions, which shows the
# chunks of B's actors arriving at the replay's host. A renders its probe's
# profile the way the guide renders B's.
monitor_args=(--seconds 600 --dds-domain 7)
if [[ $mode == ds ]]; then
  profile_name=discovery-server
  "$src/deploy/netns/dds-profile.sh" discovery-server "$a_addr" "$a_addr:11811" > "$work/A/tmp/probe.xml"
else
  profile_name=lan
  "$src/deploy/netns/dds-profile.sh" lan "$a_addr" > "$work/A/tmp/probe.xml"
fi
ip netns exec "$ns_b" "$bin_dir/netns_monitor" --no-transitions "${monitor_args[@]}" \
  --dds-profile "$profile_name" --dds-profile-file "$profile_b" > "$work/B/monitor.log" 2>&1 &
monitor_b=$!
ip netns exec "$ns_a" "$bin_dir/netns_monitor" "${monitor_args[@]}" \
  --dds-profile "$profile_name" --dds-profile-file "$work/A/tmp/probe.xml" > "$work/A/monitor.log" 2>&1 &
monitor_a=$!

# A's col-launch, with a short budget appended: 30 pre-training updates, then
# 12,000 env steps at batch 64 (the guide's config runs 300,000 at 512).
budget="--env-steps 12000 --pretrain-steps 30 --min-replay-size 200 --batch-size 64"
budget+=" --eval-every 4000 --eval-episodes 2 --checkpoint-every 0 --no-plot --max-seconds 300 --stats-seconds 0.5"
# Under ASan+UBSan (COL_SANITIZED=1) smaller networks than the config's 3 x 128, as
# in the other end-to-end tests: the same checks, a quarter of the learner's time.
[[ ${COL_SANITIZED:-0} == 1 ]] && budget+=" --actor-hidden 64 64 --critic-hidden 64 64"
launch=$(render A "$(block "$mode-A")")
launch="$launch $budget"
note "A: step $section, col-launch (budget: $budget)"
rc=0
on_host A "timeout -s INT 330 $launch" > "$work/A/launch.log" 2>&1 || rc=$?
((rc == 0)) || { tail -30 "$work/A/launch.log" >&2; fail "A's col-launch exited with $rc"; }
grep -q "learner finished its budget" "$work/A/launch.log" ||
  fail "A's col-launch did not end at the learner's budget (see launch.log)"
for a in 101 102; do
  grep -q "actor $a: weights publish-to-use latency p50" "$work/A/launch.log" ||
    fail "A's col-launch printed no weight latency line of actor $a (step 5)"
done
note "ok: A's col-launch ended at the learner's budget and reported B's actors"

# Step 6: the learner's CONTROL_SHUTDOWN reaches B's actors.
actors_left() {
  local p
  for p in $(ns_pids "$ns_b"); do
    [[ $p == "$monitor_b" ]] || echo "$p"
  done
}
deadline=$((SECONDS + 60))
until [[ -z $(actors_left) ]]; do
  ((SECONDS < deadline)) || fail "B's actors still run 60 s after A's run ended: $(actors_left | paste -sd' ')"
  sleep 0.5
done
note "ok: B's actors stopped by themselves (col-launch's shutdown crossed the link)"
kill -INT "$monitor_a" "$monitor_b" 2>/dev/null || true
wait "$monitor_a" "$monitor_b" 2>/dev/null || true

for a in 101 102; do
  grep -q "stopping after [1-9][0-9]* env steps" "$work/B/actor-$a.log" ||
    fail "actor $a on B made no env steps: $(tail -3 "$work/B/actor-$a.log")"
  grep -Eq "shutdown requested by col-(learner|launch)" "$work/B/actor-$a.log" ||
    fail "actor $a on B did not stop on the run's shutdown (col-launch's, or the learner's without a launcher): $(tail -3 "$work/B/actor-$a.log")"
  grep -Eq "chunks actor=$a chunks=[1-9]" "$work/A/monitor.log" ||
    fail "no chunk of actor $a (host B) seen on col/transitions in host A"
  grep -Eq "stats actor id=$a .*weights_received=[1-9]" "$work/B/monitor.log" ||
    fail "actor $a (host B) never reported received weights"
done
note "ok: transitions of 101 and 102 reached host A, weights reached host B"
for what in "stats replay" "stats learner" "stats actor id=0 "; do
  grep -q "$what" "$work/B/monitor.log" || fail "step 5's probe on B never saw '$what' from A"
done
note "ok: step 5's probe on B sees A's replay, learner and actor 0"

episodes=$work/A/runs/two-hosts/episodes.csv
[[ -f $episodes ]] || fail "no episodes.csv in A's run folder"
count() { awk -F, -v id="$1" -v ev="$2" 'NR > 1 && $2 == id && $4 == ev { n++ } END { print n + 0 }' "$episodes"; }
for a in 0 101 102; do
  (($(count "$a" 0) >= 1)) || fail "no training episode of actor $a in A's episodes.csv"
done
(($(count 1000 1) >= 2)) || fail "no complete evaluation (2 episodes of evaluator 1000) in A's episodes.csv"
note "ok: episodes.csv: actor 0 $(count 0 0), 101 $(count 101 0), 102 $(count 102 0) training," \
  "evaluator $(count 1000 1) evaluation episodes"
for ns in "$ns_a" "$ns_b"; do
  left=$(ns_pids "$ns")
  [[ -z $left ]] || fail "processes left in $ns: $(ps -o pid,args -p "$(paste -sd, <<< "$left")")"
done
note "ok: nothing left in either namespace"
ok=1
note "PASS"
