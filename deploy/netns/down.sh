#!/usr/bin/env bash
# Tears a netns run down, whatever state it is in: stops the processes run.sh
# recorded (SIGTERM, then SIGKILL after a grace period; a PID is only signalled
# while it still lives in one of this run's namespaces), then any process left
# inside those namespaces, then deletes the host namespaces and the bridge
# namespace (which removes the bridge and every veth), then the state folder.
# Every step runs even if an earlier one failed; the exit code says whether
# everything is gone.
#
# Usage: down.sh --run-id ID [--keep-state] [--grace SECONDS]
#   --keep-state   keep /tmp/col-netns-ID (logs) for inspection
#   --grace S      seconds between SIGTERM and SIGKILL (default 10)
set -uo pipefail
source "$(dirname "$0")/lib.sh"
netns_require_root

run=
keep=0
grace=10
while [[ $# -gt 0 ]]; do
  case "$1" in
    --run-id) run=$2; shift 2 ;;
    --keep-state) keep=1; shift ;;
    --grace) grace=$2; shift 2 ;;
    *) netns_die "unknown argument '$1' (see the header of $0)" ;;
  esac
done
[[ -n $run ]] || netns_die "--run-id is required"
netns_names "$run"

# This run's namespaces: the recorded host count if there is one, else whatever
# exists under this run's names (a half-made run).
namespaces=()
for f in /run/netns/colhost*-"$run"; do
  [[ -e $f ]] && namespaces+=("$(basename "$f")")
done
[[ -e /run/netns/$NETNS_BRIDGE_NS ]] && namespaces+=("$NETNS_BRIDGE_NS")

ours() {  # ours PID: true while PID lives in one of this run's namespaces
  local id
  id=$(ip netns identify "$1" 2>/dev/null) || return 1
  [[ -n $id ]] || return 1
  local ns
  for ns in "${namespaces[@]}"; do [[ $id == "$ns" ]] && return 0; done
  return 1
}

pids=()
if [[ -d $NETNS_STATE/pids ]]; then
  for f in "$NETNS_STATE"/pids/*.pid; do
    [[ -e $f ]] || continue
    pid=$(cat "$f")
    [[ $pid =~ ^[0-9]+$ ]] && ours "$pid" && pids+=("$pid")
  done
fi
for ns in "${namespaces[@]}"; do
  for pid in $(ip netns pids "$ns" 2>/dev/null); do pids+=("$pid"); done
done

killed_hard=0
if [[ ${#pids[@]} -gt 0 ]]; then
  for pid in "${pids[@]}"; do ours "$pid" && kill -TERM "$pid" 2>/dev/null; done
  deadline=$((SECONDS + grace))
  while ((SECONDS < deadline)); do
    alive=0
    for pid in "${pids[@]}"; do ours "$pid" && alive=1; done
    ((alive == 0)) && break
    sleep 0.2
  done
  for pid in "${pids[@]}"; do
    if ours "$pid"; then
      netns_log "pid $pid ignored SIGTERM for ${grace}s: SIGKILL"
      kill -KILL "$pid" 2>/dev/null && killed_hard=1
    fi
  done
  sleep 0.2
fi

rc=0
for ns in "${namespaces[@]}"; do
  ip netns del "$ns" 2>/dev/null || { netns_log "could not delete namespace $ns"; rc=1; }
done
# A SIGKILLed Fast DDS process leaves shared-memory segments; this removes only
# segments no live process holds.
if ((killed_hard == 1)) && command -v fastdds >/dev/null; then
  fastdds shm clean >/dev/null 2>&1 || true
fi
for ns in "${namespaces[@]}"; do
  [[ -e /run/netns/$ns ]] && { netns_log "namespace $ns still exists"; rc=1; }
done
if ((keep == 0)); then rm -rf "$NETNS_STATE"; fi
((rc == 0)) && netns_log "run $run removed"
exit $rc
