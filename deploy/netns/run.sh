#!/usr/bin/env bash
# Starts a col topology on a netns run made by up.sh: in host 0 the Discovery
# Server (--mode ds), col-replay and col-learner; in each host i >= 1 one
# col-actor with id i; in host 1 also the evaluator (col-actor --eval, id 1000,
# as in docker-compose.yml). Flags come from deploy/topology.env (COL_*_FLAGS) plus
# the per-process ones added here; every process gets its host's rendered DDS
# profile. PIDs go to the state folder's pids/, output to logs/ (down.sh stops
# them). Exits non-zero, leaving the run for down.sh, if a start fails.
#
# Usage: run.sh --run-id ID --mode lan|ds --bin-dir DIR --demos FILE --out DIR
#               [--one-host] [--no-evaluator] [--domain N] [--print]
#        run.sh --run-id ID --mode lan|ds exec HOST NAME -- COMMAND [ARGS...]
#   --mode lan     multicast discovery (profile COL_LAN_PROFILE)
#   --mode ds      Discovery Server in host 0 (profile COL_DS_PROFILE), no multicast needed
#   --mode local   the one-machine default profile local (loopback + shared memory,
#                  deploy/fastdds/local.xml); only with --one-host (the baseline of
#                  tests/integration/netns_bench.sh)
#   --bin-dir DIR  folder of col-replay, col-learner, col-actor (build/<preset>/bin)
#   --demos FILE   demonstrations for the replay's expert buffer (col-env record)
#   --out DIR      learner run folder (metrics, checkpoints)
#   --one-host     run the actors and the evaluator in host 0 too (the single-host
#                  baseline, same profile)
#   --no-evaluator start no evaluator (benchmarks: actors only)
#   --domain N     DDS domain (default COL_DDS_DOMAIN); matters only with --mode local,
#                  whose shared-memory segments /dev/shm (shared by all namespaces)
#                  names after the domain's ports
#   --print        print the command lines, one per line as "HOST NAME ARGS...", start nothing
#   exec           start one more recorded process NAME in HOST (e.g. a monitor)
# Extra flags per role: COL_REPLAY_EXTRA, COL_LEARNER_EXTRA, COL_ACTOR_EXTRA,
# COL_EVALUATOR_EXTRA (word-split), e.g. COL_LEARNER_EXTRA="--pretrain-steps 50 --env-steps 5000".
set -euo pipefail
source "$(dirname "$0")/lib.sh"

run=
mode=
bin_dir=
demos=
out=
print=0
one_host=0
evaluator=1
sub=
while [[ $# -gt 0 ]]; do
  case "$1" in
    --run-id) run=$2; shift 2 ;;
    --mode) mode=$2; shift 2 ;;
    --bin-dir) bin_dir=$2; shift 2 ;;
    --demos) demos=$2; shift 2 ;;
    --out) out=$2; shift 2 ;;
    --print) print=1; shift ;;
    --one-host) one_host=1; shift ;;
    --no-evaluator) evaluator=0; shift ;;
    --domain) COL_DDS_DOMAIN=$2; shift 2 ;;
    exec) sub="exec"; shift; break ;;
    *) netns_die "unknown argument '$1' (see the header of $0)" ;;
  esac
done
case "$mode" in
  lan) profile=$COL_LAN_PROFILE ;;
  ds) profile=$COL_DS_PROFILE ;;
  local) profile=local ;;
  *) netns_die "--mode must be lan, ds or local" ;;
esac
[[ -n $run ]] || netns_die "--run-id is required (the id up.sh printed)"
if ((print == 1)); then
  netns_names "$run"
  NETNS_HOSTS=${NETNS_HOSTS:-$COL_NETNS_HOSTS}
  [[ -f $NETNS_STATE/run.env ]] && source "$NETNS_STATE/run.env"
else
  netns_require_root
  netns_load "$run"
fi

dds_flags() {  # dds_flags HOST: sets dds to the DDS flags of a process on HOST
  local file=$NETNS_STATE/host$1/$profile.xml
  [[ $mode == local ]] && file=$COL_DEPLOY_DIR/fastdds/local.xml
  dds=(--dds-domain "$COL_DDS_DOMAIN" --dds-profile "$profile" --dds-profile-file "$file")
}

# start HOST NAME COMMAND...: runs COMMAND in HOST's namespace in the background.
start() {
  local host=$1 name=$2
  shift 2
  if ((print == 1)); then
    echo "$host $name $*"
    return
  fi
  [[ ! -e $NETNS_STATE/pids/$name.pid ]] || netns_die "$name is already recorded in run $run"
  local ns
  ns=$(netns_host_ns "$host")
  # ip netns exec execs the command, so $! is the command's own PID.
  ip netns exec "$ns" "$@" > "$NETNS_STATE/logs/$name.log" 2>&1 < /dev/null &
  echo $! > "$NETNS_STATE/pids/$name.pid"
  echo "$ns" > "$NETNS_STATE/pids/$name.ns"
  netns_log "$name pid $! in $ns"
}

if [[ $sub == exec ]]; then
  [[ $# -ge 4 && $3 == -- ]] || netns_die "usage: run.sh --run-id ID --mode M exec HOST NAME -- COMMAND..."
  host=$(netns_host_index "$1")
  name=$2
  shift 3
  start "$host" "$name" "$@"
  exit 0
fi

[[ -n $bin_dir && -n $demos && -n $out ]] || netns_die "--bin-dir, --demos and --out are required"
[[ $mode != local ]] || ((one_host == 1)) || netns_die "--mode local needs --one-host (shared memory and loopback do not cross hosts)"
if ((print == 0)); then
  for b in col-replay col-learner col-actor; do
    [[ -x $bin_dir/$b ]] || netns_die "$bin_dir/$b not found (build first)"
  done
  [[ -f $demos ]] || netns_die "demonstrations $demos not found"
  mkdir -p "$out"
fi

if [[ $mode == ds ]]; then
  command -v fast-discovery-server >/dev/null || ((print == 1)) ||
    netns_die "fast-discovery-server not found (Debian package fastdds-tools)"
  # The server binary itself, not the `fastdds discovery` Python wrapper, so
  # the recorded PID is the server's; UDP only (its profile in the same file),
  # so it leaves no shared memory behind.
  start 0 discovery-server fast-discovery-server -i "$COL_DS_ID" -l "$(netns_host_addr 0)" \
    -p "$COL_DS_PORT" -x "discovery-server-process@$NETNS_STATE/host0/$COL_DS_PROFILE.xml"
fi
dds_flags 0
# shellcheck disable=SC2086  # the *_FLAGS and *_EXTRA strings are word lists
start 0 col-replay "$bin_dir/col-replay" $COL_REPLAY_FLAGS --demos "$demos" \
  ${COL_REPLAY_EXTRA:-} "${dds[@]}"
# shellcheck disable=SC2086
start 0 col-learner "$bin_dir/col-learner" $COL_LEARNER_FLAGS --out "$out" \
  ${COL_LEARNER_EXTRA:-} "${dds[@]}"
for ((i = 1; i < NETNS_HOSTS; i++)); do
  host=$i
  ((one_host == 0)) || host=0
  dds_flags "$host"
  # shellcheck disable=SC2086
  start "$host" "col-actor-$i" "$bin_dir/col-actor" $COL_ACTOR_FLAGS --actor-id "$i" \
    --seed "$((COL_SEED * 1000 + i))" ${COL_ACTOR_EXTRA:-} "${dds[@]}"
done
if ((evaluator == 1)); then
  host=1
  ((one_host == 0)) || host=0
  dds_flags "$host"
  # shellcheck disable=SC2086
  start "$host" col-evaluator "$bin_dir/col-actor" $COL_EVALUATOR_FLAGS --actor-id 1000 \
    ${COL_EVALUATOR_EXTRA:-} "${dds[@]}"
fi
