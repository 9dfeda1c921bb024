#!/usr/bin/env bash
# Network faults on an actor host of the deploy/netns topology (issue 14): host 0
# runs col-replay + col-learner, hosts 1 and 2 one col-actor each (multicast
# discovery, --mode lan). On host 2, inside its own namespace:
#   1. for 20 s, 10 % of its packets dropped both ways (iptables' statistic match)
#      and every packet that passes held 50 ms each way (an NFQUEUE that nfq_delay
#      serves: this kernel has no sch_netem, `tc qdisc add ... netem` answers
#      "Specified qdisc kind is unknown"): its chunks keep arriving, its weights
#      arrive at least 50 ms after they were published, its insert credit never
#      lapses, the learner keeps updating;
#   2. then cut off the bridge for 30 s (three DDS leases): the learner goes on
#      with host 1's data; plugged back in, host 2's chunks arrive again and it
#      acts with weights at least as new as those published when it came back;
#   3. stopped in order (actors, then learner and replay), the replay's final
#      checkpoint holds every transition the two actors sent, exactly once
#      (`col-replay inspect`: agent rows == the sum of the actors' "sent N steps",
#      no row twice).
# Fails (never skips) without root or the binaries. Cleans up everything it made
# (namespaces, processes, rules: they live in the namespaces it deletes), also on
# failure; the logs of a failed run are kept in $COL_BINARY_DIR/Testing/netns-faults.
#
# Usage: netns_faults_test.sh --bin-dir DIR
set -euo pipefail

bin_dir=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin-dir) bin_dir=$2; shift 2 ;;
    *) echo "netns_faults_test: unknown argument '$1'" >&2; exit 2 ;;
  esac
done

src=${COL_SOURCE_DIR:-$(cd "$(dirname "$0")/../.." && pwd)}
netns=$src/deploy/netns
fail() { echo "netns_faults_test FAIL: $*" >&2; exit 1; }
note() { echo "netns_faults_test $(date +%T) $*" >&2; }

[[ $(id -u) -eq 0 ]] || fail "needs root for network namespaces (CI runs as root)"
[[ -n $bin_dir ]] || fail "--bin-dir is required"
for b in col-replay col-learner col-actor col-env netns_monitor nfq_delay; do
  [[ -x $bin_dir/$b ]] || fail "$bin_dir/$b not built"
done
command -v iptables >/dev/null || fail "iptables missing (deploy/install-deps.sh)"
source "$src/deploy/topology.env"

slow=1
[[ ${COL_SANITIZED:-0} == 1 ]] && slow=2
test_deadline=$((SECONDS + 200 * slow))
run=$(head -c 64 /dev/urandom | tr -dc 'a-z0-9' | head -c 6)
work=$(mktemp -d "/tmp/col-netns-faults-$run.XXXX")
state=/tmp/col-netns-$run
ok=0
delayer=
cleanup() {
  set +e
  [[ -n $delayer ]] && kill -TERM "$delayer" 2>/dev/null && wait "$delayer" 2>/dev/null
  if ((ok == 0)) && [[ -d $state ]]; then
    keep=${COL_BINARY_DIR:-$work}/Testing/netns-faults
    rm -rf "$keep"
    mkdir -p "$keep"
    cp -r "$state/logs" "$keep/" 2>/dev/null
    echo "netns_faults_test logs kept in $keep" >&2
  fi
  "$netns/down.sh" --run-id "$run" --grace 10 >&2
  local left
  left=$(ip netns list | grep -c -- "-$run\b")
  ((left == 0)) || echo "netns_faults_test FAIL: $left namespaces of run $run left" >&2
  rm -rf "$work"
}
trap cleanup EXIT

"$bin_dir/col-env" record --env "$COL_ENV" --expert heuristic --episodes 3 --seed 0 \
  --out "$work/demos.pb" > "$work/col-env.log" 2>&1 || { cat "$work/col-env.log" >&2; fail "col-env record"; }
"$netns/up.sh" --run-id "$run" --hosts 3 --multicast on > /dev/null
profile=$COL_LAN_PROFILE
monitor_log=$state/logs/monitor.log
"$netns/run.sh" --run-id "$run" --mode lan exec 0 monitor -- "$bin_dir/netns_monitor" \
  --dds-domain "$COL_DDS_DOMAIN" --dds-profile "$profile" \
  --dds-profile-file "$state/host0/$profile.xml"
ckpt=$work/replay.ckpt
COL_LEARNER_EXTRA="--pretrain-steps 30 --env-steps 10000000 --min-replay-size 200 --batch-size 64 --actor-hidden 64 64 --critic-hidden 64 64 --stats-seconds 0.5" \
COL_ACTOR_EXTRA="--stats-seconds 0.5" \
COL_REPLAY_EXTRA="--min-size 200 --samples-per-insert 64 --block-inserts --agent-capacity 5000000 --checkpoint $ckpt --checkpoint-seconds 2 --stats-seconds 0.5" \
  "$netns/run.sh" --run-id "$run" --mode lan --no-evaluator --bin-dir "$bin_dir" \
  --demos "$work/demos.pb" --out "$work/run"

now() { date +%s.%N; }
last() {
  awk -v pat="$1" -v f="$2" -v since="${3:-0}" '
    $0 ~ pat { t = substr($1, 3) + 0; if (t < since) next;
               for (i = 2; i <= NF; i++) { split($i, kv, "="); if (kv[1] == f) v = kv[2] } }
    END { print v }' "$monitor_log"
}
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
learner_step_ge() { ge "$(last "stats learner " step)" "$1"; }

for a in 1 2; do
  wait_for 90 "transitions of col-actor-$a (host $a) reach host 0" chunks_from "$a"
  wait_for 60 "weights reach col-actor-$a (host $a)" weights_at "$a"
done

# 1: 10 % loss and 50 ms delay on host 2, both ways, for 20 s.
h2=colhost2-$run
chunks2=$(last "chunks actor=2 " chunks)
step=$(last "stats learner " step)
version2=$(last "stats actor id=2 " policy_version)
ip netns exec "$h2" "$bin_dir/nfq_delay" --queue 0 --delay-ms 50 \
  > "$work/nfq_delay.out" 2> "$work/nfq_delay.err" &
delayer=$!
sleep 0.5
kill -0 "$delayer" 2>/dev/null || fail "nfq_delay did not start: $(cat "$work/nfq_delay.err")"
for chain in INPUT OUTPUT; do
  io=-i; [[ $chain == OUTPUT ]] && io=-o
  ip netns exec "$h2" iptables -A "$chain" ! "$io" lo -m statistic --mode random --probability 0.1 -j DROP
  ip netns exec "$h2" iptables -A "$chain" ! "$io" lo -j NFQUEUE --queue-num 0 --queue-bypass
done
t_loss=$(now)
sleep 20
wait_for 10 "col-actor-2's chunks keep arriving through 10 % loss and 50 ms delay" \
  chunks_from 2 "$t_loss" $((chunks2 + 1))
wait_for 10 "col-learner keeps updating" learner_step_ge $((step + 1))
late() { ge "$(last "stats actor id=$1 " weights_latency_ms "$t_loss")" "$2"; }
wait_for 10 "col-actor-2's weights arrive >= 50 ms after they were published" late 2 50
# And they kept coming: a learner publishing ~57 snapshots/s on reliable KeepLast 1
# replaced each one before its fragments were repaired over this link, and actor 2
# acted with one version through the whole loss (issue 14; col-learner now holds a
# snapshot until the previous one is acknowledged, WeightsHold).
wait_for 10 "col-actor-2 takes >= 10 new weight versions during the loss" \
  weights_at 2 "$t_loss" $((${version2:-0} + 10))
# Measured without the hold: actor 2 took 71 of 1,236 versions in the 20 s (lag 1,165);
# with it 206 of 207 (lag 1). Stats from host 2 arrive late, hence the margin.
keeps_up() {
  local learner actor
  learner=$(last "stats learner " weights_version) actor=$(last "stats actor id=2 " policy_version)
  [[ -n $learner && -n $actor ]] && ((learner - actor <= 50))
}
wait_for 10 "col-actor-2 keeps up with the learner's weights through the loss (lag <= 50)" keeps_up
dropped=$(ip netns exec "$h2" iptables -L OUTPUT -v -x -n | awk '/statistic/ { print $1; exit }')
((${dropped:-0} > 0)) || fail "the loss rule dropped nothing (rule not hit?)"
ip netns exec "$h2" iptables -F
kill -TERM "$delayer"
wait "$delayer" || fail "nfq_delay failed: $(cat "$work/nfq_delay.err")"
delayer=
held=$(sed -n 's/.*delayed \([0-9]*\) packets.*/\1/p' "$work/nfq_delay.out")
((${held:-0} > 100)) || fail "nfq_delay held ${held:-no} packets: $(cat "$work/nfq_delay.out")"
note "host 2 lost $dropped of its outgoing packets, $held were held 50 ms; weights latency of" \
  "actor 2 $(last "stats actor id=2 " weights_latency_ms "$t_loss") ms, of actor 1" \
  "$(last "stats actor id=1 " weights_latency_ms "$t_loss") ms; chunks from host 2 $chunks2 ->" \
  "$(last "chunks actor=2 " chunks); actor 2's version $version2 ->" \
  "$(last "stats actor id=2 " policy_version)" "(learner at" \
  "$(last "stats learner " weights_version), $(last "stats learner " updates_per_s) upd/s," \
  "$(last "stats learner " weights_held) snapshots held for acknowledgment," \
  "$(last "stats learner " weights_hold_timeouts) after the 1 s limit)"

# The credit kept coming through the loss (a reliable KeepLast-1 credit topic did
# not: actor 2 paused for want of it until the loss ended).
lost_credit=$(grep -c "no insert credit from col-replay" "$state/logs/col-actor-2.log" || true)
((lost_credit == 0)) || fail "col-actor-2 lost the insert credit during the loss: $(grep -m1 "no insert credit" "$state/logs/col-actor-2.log")"

# 2: cut off for 30 s, then plugged back in.
step=$(last "stats learner " step)
"$netns/link-down.sh" --run-id "$run" 2
sleep 30
wait_for 10 "col-learner keeps updating while host 2 is cut off" learner_step_ge $((step + 1))
alive col-replay col-learner col-actor-1 col-actor-2
version_at_up=$(last "stats learner " weights_version)
chunks2=$(last "chunks actor=2 " chunks)
"$netns/link-up.sh" --run-id "$run" 2
t_up=$(now)
wait_for 60 "col-actor-2 rejoins: its chunks reach host 0 again" \
  chunks_from 2 "$t_up" $((chunks2 + 1))
wait_for 45 "col-actor-2 acts with weights >= version $version_at_up (published at link-up)" \
  weights_at 2 "$t_up" "$version_at_up"
sleep 3  # what it kept through the cut goes out again (--resend-ms 5000 after it was sent)

# 3: stop in order; every transition sent is in the final checkpoint once.
for a in 1 2; do kill -TERM "$(cat "$state/pids/col-actor-$a.pid")"; done
for a in 1 2; do
  for _ in $(seq 150); do kill -0 "$(cat "$state/pids/col-actor-$a.pid")" 2>/dev/null || break; sleep 0.2; done
done
for p in col-learner col-replay; do kill -TERM "$(cat "$state/pids/$p.pid")"; done
for _ in $(seq 150); do kill -0 "$(cat "$state/pids/col-replay.pid")" 2>/dev/null || break; sleep 0.2; done
sent=0
for a in 1 2; do
  n=$(grep -o "col-actor/$a sent [0-9]* steps" "$state/logs/col-actor-$a.log" | awk '{print $3}')
  [[ -n $n ]] || fail "col-actor-$a did not report what it sent (logs/col-actor-$a.log)"
  sent=$((sent + n))
  note "col-actor-$a: $(grep -c "again" "$state/logs/col-actor-$a.log" || true) resend line(s)"
done
summary=$("$bin_dir/col-replay" inspect "$ckpt")
note "final checkpoint: $summary"
rows=$(sed -n 's/.*agent_rows=\([0-9]*\).*/\1/p' <<< "$summary")
dups=$(sed -n 's/.*agent_duplicate_rows=\([0-9]*\).*/\1/p' <<< "$summary")
((rows == sent)) || fail "the actors sent $sent transitions, the final checkpoint holds $rows"
((dups == 0)) || fail "$dups transitions stored twice"
ok=1
note "PASS: $sent transitions sent, $rows in the final checkpoint, none twice"
