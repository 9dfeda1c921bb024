# shellcheck shell=bash
# Shared by deploy/netns/*.sh (sourced, not run): the topology, the names of one
# run's namespaces and its state folder, and small helpers. Every name carries
# the run id, so parallel runs never collide.
#
# Layout of run RUN (N hosts):
#   namespace colnet-RUN      bridge colbr, ports h0..h(N-1)
#   namespace colhostI-RUN    lo, eth0 = ${COL_NETNS_SUBNET}.(10+I)/24 (veth to hI)
#   state folder /tmp/col-netns-RUN (COL_NETNS_STATE_ROOT overrides /tmp):
#     run.env          what up.sh made (hosts, multicast)
#     hostI/*.xml      host I's rendered DDS profiles
#     pids/NAME.pid    processes run.sh started (NAME.ns holds the namespace)
#     logs/NAME.log    their output

COL_NETNS_DIR=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
COL_DEPLOY_DIR=$(cd "$COL_NETNS_DIR/.." && pwd)
# shellcheck source=../topology.env
source "${COL_TOPOLOGY_FILE:-$COL_DEPLOY_DIR/topology.env}"

netns_die() { echo "$(basename "$0"): $*" >&2; exit 2; }
netns_log() { echo "$(basename "$0"): $*" >&2; }

netns_require_root() {
  [[ $(id -u) -eq 0 ]] || netns_die "must run as root (network namespaces)"
  command -v ip >/dev/null || netns_die "ip (iproute2) not found"
}

# netns_names RUN: sets the names of run RUN.
netns_names() {
  local run=$1
  [[ $run =~ ^[a-z0-9]{1,8}$ ]] || netns_die "run id '$run' must be 1-8 of [a-z0-9]"
  # shellcheck disable=SC2034  # used by the scripts that source this file
  NETNS_RUN=$run
  # shellcheck disable=SC2034
  NETNS_BRIDGE_NS=colnet-$run
  # shellcheck disable=SC2034
  NETNS_BRIDGE=colbr
  NETNS_STATE=${COL_NETNS_STATE_ROOT:-/tmp}/col-netns-$run
}

netns_host_ns() { echo "colhost$1-$NETNS_RUN"; }
netns_host_addr() { echo "$COL_NETNS_SUBNET.$((10 + $1))"; }

# netns_load RUN: names plus what up.sh recorded (NETNS_HOSTS, NETNS_MULTICAST).
netns_load() {
  netns_names "$1"
  [[ -f $NETNS_STATE/run.env ]] || netns_die "no run '$1' ($NETNS_STATE/run.env missing; up.sh first)"
  # shellcheck disable=SC1091
  source "$NETNS_STATE/run.env"
}

# netns_host_index HOST: accepts 2, host2 or colhost2-RUN.
netns_host_index() {
  local h=${1#colhost}
  h=${h#host}
  h=${h%%-*}
  [[ $h =~ ^[0-9]+$ ]] && ((h < NETNS_HOSTS)) || netns_die "no host '$1' in run $NETNS_RUN (0..$((NETNS_HOSTS - 1)))"
  echo "$h"
}

# netns_end NS...: ends every process inside the namespaces (SIGTERM, then SIGKILL to
# those still there after 10 s; nothing outside them is signalled) and deletes the
# namespaces. Prints the namespaces that could not be deleted; non-zero if any.
netns_end() {
  local ns p left rc=0
  for ns in "$@"; do
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -TERM "$p" 2>/dev/null; done
  done
  for _ in $(seq 50); do
    left=
    for ns in "$@"; do left+=$(ip netns pids "$ns" 2>/dev/null); done
    [[ -z $left ]] && break
    sleep 0.2
  done
  for ns in "$@"; do
    for p in $(ip netns pids "$ns" 2>/dev/null); do kill -KILL "$p" 2>/dev/null; done
  done
  sleep 0.2
  for ns in "$@"; do
    ip netns del "$ns" 2>/dev/null
    [[ -e /run/netns/$ns ]] && { echo "$ns"; rc=1; }
  done
  return $rc
}
