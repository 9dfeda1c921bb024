#!/usr/bin/env bash
# Creates the netns test topology: N network namespaces colhost0-RUN.. (one per
# "host", loopback up, eth0 at ${COL_NETNS_SUBNET}.(10+i)/24) joined by the
# bridge colbr in its own namespace colnet-RUN. Nothing touches the root
# namespace's interfaces or routes, so no packet can leave these namespaces.
# Also renders each host's DDS profiles (lan, discovery-server) into the state
# folder. On any failure it removes what it made.
#
# Usage: up.sh [--run-id ID] [--hosts N] [--multicast on|off]
#   --run-id ID      1-8 of [a-z0-9] (default: random); names and state use it
#   --hosts N        hosts, >= 3 (default COL_NETNS_HOSTS of deploy/topology.env)
#   --multicast off  the bridge drops every multicast frame (snooping off and
#                    mcast_flood off on each port), so only a Discovery Server
#                    can introduce the hosts. `ip link set multicast off` is not
#                    used: the kernel still sends multicast on such a link.
# Prints the run id on stdout.
set -euo pipefail
source "$(dirname "$0")/lib.sh"
netns_require_root

run=$(head -c 64 /dev/urandom | tr -dc 'a-z0-9' | head -c 6)
hosts=$COL_NETNS_HOSTS
multicast=on
while [[ $# -gt 0 ]]; do
  case "$1" in
    --run-id) run=$2; shift 2 ;;
    --hosts) hosts=$2; shift 2 ;;
    --multicast) multicast=$2; shift 2 ;;
    *) netns_die "unknown argument '$1' (see the header of $0)" ;;
  esac
done
[[ $hosts =~ ^[0-9]+$ ]] && ((hosts >= 3 && hosts <= 200)) || netns_die "--hosts $hosts: need 3..200"
[[ $multicast == on || $multicast == off ]] || netns_die "--multicast $multicast: on or off"
netns_names "$run"
[[ -e /run/netns/$NETNS_BRIDGE_NS ]] && netns_die "run $run exists already (down.sh --run-id $run)"

mkdir -p "$NETNS_STATE/pids" "$NETNS_STATE/logs"
cat > "$NETNS_STATE/run.env" <<STATE
NETNS_HOSTS=$hosts
NETNS_MULTICAST=$multicast
STATE

done_ok=0
cleanup_on_error() {
  [[ $done_ok -eq 1 ]] && return
  netns_log "setup failed; removing run $run"
  "$COL_NETNS_DIR/down.sh" --run-id "$run" >&2 || true
}
trap cleanup_on_error EXIT

# Quiet namespaces: no IPv6 (no router solicitations or MLD on the bridge).
quiet_ns() {
  ip netns exec "$1" sh -c 'echo 1 > /proc/sys/net/ipv6/conf/all/disable_ipv6;
                            echo 1 > /proc/sys/net/ipv6/conf/default/disable_ipv6' 2>/dev/null || true
}

ip netns add "$NETNS_BRIDGE_NS"
quiet_ns "$NETNS_BRIDGE_NS"
# No IGMP snooping: the bridge floods multicast like a plain switch without a
# querier would, so group membership never depends on the order hosts joined.
ip -n "$NETNS_BRIDGE_NS" link add "$NETNS_BRIDGE" type bridge mcast_snooping 0
ip -n "$NETNS_BRIDGE_NS" link set "$NETNS_BRIDGE" up

for ((i = 0; i < hosts; i++)); do
  ns=$(netns_host_ns "$i")
  ip netns add "$ns"
  quiet_ns "$ns"
  ip -n "$ns" link set lo up
  # Both ends are created inside their namespaces: never a device in the root one.
  ip link add eth0 netns "$ns" type veth peer name "h$i" netns "$NETNS_BRIDGE_NS"
  ip -n "$NETNS_BRIDGE_NS" link set "h$i" master "$NETNS_BRIDGE"
  if [[ $multicast == off ]]; then
    bridge -n "$NETNS_BRIDGE_NS" link set dev "h$i" mcast_flood off
  fi
  ip -n "$NETNS_BRIDGE_NS" link set "h$i" up
  ip -n "$ns" addr add "$(netns_host_addr "$i")/24" dev eth0
  ip -n "$ns" link set eth0 up
  # Multicast for this subnet's hosts goes out of eth0 (there is no default route).
  ip -n "$ns" route add 224.0.0.0/4 dev eth0

  mkdir -p "$NETNS_STATE/host$i"
  "$COL_NETNS_DIR/dds-profile.sh" "$COL_LAN_PROFILE" "$(netns_host_addr "$i")" \
    > "$NETNS_STATE/host$i/$COL_LAN_PROFILE.xml"
  "$COL_NETNS_DIR/dds-profile.sh" "$COL_DS_PROFILE" "$(netns_host_addr "$i")" \
    "$(netns_host_addr 0):$COL_DS_PORT" > "$NETNS_STATE/host$i/$COL_DS_PROFILE.xml"
done
done_ok=1
netns_log "run $run: $hosts hosts on $COL_NETNS_SUBNET.0/24, multicast $multicast, state $NETNS_STATE"
echo "$run"
